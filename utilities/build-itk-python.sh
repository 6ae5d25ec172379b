#!/usr/bin/env bash
# Builds ITK with Python wrapping and this module enabled (Module_TsallisRegistration=ON, from this work tree),
# then runs the module's Python tests (wrapping/test) against that build.
#
#   utilities/build-itk-python.sh WORK_DIR [JOBS]
#
# WORK_DIR (outside the repository) receives Debian's ITK 5.2.1 source, the build tree itk-build/ (several GB),
# logs/ and timings.log. The script is resumable: each stage leaves a marker or is incremental, so running it
# again continues where an interrupted run stopped (make keeps what it finished; ccache keeps compiled objects).
# timings.log records the start and end of every stage, so the build time summed over several runs is known.
#
# What it builds: Debian's ITK 5.2.1 source (apt-get source insighttoolkit5, which needs a deb-src line), shared
# libraries, Release, ITK_WRAP_PYTHON=ON with Debian's CastXML and SWIG, float (and unsigned char, needed by
# ITK's own IO wrapping) pixels, dimensions 2 and 3, only the modules this module and its Python tests need
# (with ITKBridgeNumPy, for itk.image_view_from_array). Changes made to ITK 5.2.1's source:
#   - CastXML parses with the configured C++ standard (5.2.1 hard-codes C++11; this module is C++17), emulating
#     g++ without sized deallocation (which CastXML 0.5.1 cannot parse in libstdc++ 12);
#   - itk/support/types.py uses numpy.bool_ instead of numpy.bool, which numpy 1.24 removed;
#   - the Python modules are linked without link-time optimisation (hours of linking on 2 cores).
# ITK 5.2.1 with Debian's SWIG 4.1 prints two harmless lines at import ("ios_base_sync_with_stdio not found in
# module ITKPyBase ..."): SWIG 4.1 no longer flattens static methods, which 5.2.1's loader still looks for.
# Needs the Debian packages castxml swig python3-dev python3-numpy python3-pytest dpkg-dev (installed if missing).
set -euo pipefail

if [ $# -lt 1 ] || [ "$1" = "-h" ] || [ "$1" = "--help" ]; then
  echo "usage: $0 WORK_DIR [JOBS]" >&2
  exit 2
fi
MODULE=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
WORK=$(mkdir -p "$1" && cd "$1" && pwd)
JOBS=${2:-$(nproc)}
case "$WORK/" in
  "$MODULE"/*)
    echo "$0: WORK_DIR must be outside the repository ($MODULE)" >&2
    exit 2
    ;;
esac
ITK_SRC="$WORK/InsightToolkit-5.2.1"
BUILD="$WORK/itk-build"
PYTHON=/usr/bin/python3
mkdir -p "$WORK/logs"

stamp() { echo "$(date -u +%Y-%m-%dT%H:%M:%SZ) $(date +%s) $*" >>"$WORK/timings.log"; }
# A run ended by a signal (a session stopped, Ctrl-C) says so, so that its time is known.
trap 'stamp "stopped by a signal"; exit 143' TERM INT HUP
# The time of the stages so far, summed over all runs: each "start" line counts until the next line.
summed_time() {
  awk '{ if (t) s += $2 - t; t = ($0 ~ / start/) ? $2 : 0 }
       END { printf "%d h %02d min", s / 3600, (s % 3600) / 60 }' "$WORK/timings.log"
}

# 0. Packages.
packages=(castxml swig python3-dev python3-numpy python3-pytest dpkg-dev ccache)
bash "$MODULE/utilities/install-debian-packages.sh" "${packages[@]}"

# 1. Source, extracted and patched once.
if [ ! -f "$WORK/.source-ready" ]; then
  stamp "source start"
  (
    cd "$WORK"
    if [ ! -f insighttoolkit5_5.2.1.orig.tar.xz ]; then
      if ! apt-get source --download-only insighttoolkit5 >logs/source.log 2>&1; then
        echo "$0: 'apt-get source insighttoolkit5' failed (logs/source.log): add a deb-src line for bookworm" \
          "(see README) and run apt-get update" >&2
        exit 1
      fi
    fi
    rm -rf "$ITK_SRC"
    tar xf insighttoolkit5_5.2.1.orig.tar.xz
  )
  touch "$WORK/.source-ready"
  stamp "source end"
fi

# The changes to ITK 5.2.1 (idempotent, so that a tree patched by an older version of this script is completed).
castxmlLists="$ITK_SRC/Wrapping/Generators/CastXML/CMakeLists.txt"
# (Each file is edited only when it still needs it: an edit would make CMake configure ITK again.)
if grep -q 'CMAKE_CXX11_STANDARD_COMPILE_OPTION' "$castxmlLists"; then
  sed -i 's/CMAKE_CXX11_EXTENSION_COMPILE_OPTION/CMAKE_CXX${CMAKE_CXX_STANDARD}_EXTENSION_COMPILE_OPTION/;
          s/CMAKE_CXX11_STANDARD_COMPILE_OPTION/CMAKE_CXX${CMAKE_CXX_STANDARD}_STANDARD_COMPILE_OPTION/' "$castxmlLists"
fi
# From C++14 on g++ announces sized deallocation, and CastXML's clang then rejects libstdc++ 12's allocator
# ("selects non-usual deallocation function"): CastXML emulates g++ without it.
if ! grep -q 'fno-sized-deallocation' "$castxmlLists"; then
  sed -i 's/^\( *\)set(_castxml_cc_flags ${CMAKE_CXX_FLAGS})/\1set(_castxml_cc_flags "${CMAKE_CXX_FLAGS} -fno-sized-deallocation")/' \
    "$castxmlLists"
fi
grep -q 'CMAKE_CXX${CMAKE_CXX_STANDARD}_STANDARD_COMPILE_OPTION' "$castxmlLists"
grep -q 'fno-sized-deallocation' "$castxmlLists"
# ITK turns on link-time optimisation for every wrapped Python module in Release builds. On 2 cores the LTO link
# of _ITKCommonPython.so alone ran for over half an hour here, for a speed-up of glue code that no test measures:
# the modules are built without it.
pythonLists="$ITK_SRC/Wrapping/Generators/Python/CMakeLists.txt"
if grep -q 'INTERPROCEDURAL_OPTIMIZATION_RELEASE TRUE' "$pythonLists"; then
  sed -i 's/INTERPROCEDURAL_OPTIMIZATION_RELEASE TRUE/INTERPROCEDURAL_OPTIMIZATION_RELEASE FALSE/' "$pythonLists"
fi
grep -q 'INTERPROCEDURAL_OPTIMIZATION_RELEASE FALSE' "$pythonLists"
typesPy="$ITK_SRC/Wrapping/Generators/Python/itk/support/types.py"
if grep -q 'np\.bool)' "$typesPy"; then sed -i 's/np\.bool)/np.bool_)/' "$typesPy"; fi
grep -q 'np.bool_)' "$typesPy"

# The module itself, from this work tree.
mkdir -p "$ITK_SRC/Modules/External"
ln -sfn "$MODULE" "$ITK_SRC/Modules/External/TsallisRegistration"

# 2. Configure (once; later builds re-run CMake by themselves when a CMake file changed). The modules: this
# module's dependencies, the image formats its tests read, and ITKBridgeNumPy (itk.image_view_from_array,
# itk.array_from_matrix).
modules=()
for m in $(sed -n '/^ *DEPENDS/,/TEST_DEPENDS/p' "$MODULE/itk-module.cmake" | grep -o 'ITK[A-Za-z0-9]*') \
  ITKIOImageBase ITKIOPNG ITKIOMeta ITKIONIFTI ITKBridgeNumPy; do
  modules+=("-DModule_$m=ON")
done
if [ -f "$BUILD/CMakeCache.txt" ] && grep -q '^Module_TsallisRegistration:BOOL=ON' "$BUILD/CMakeCache.txt"; then
  # A build configured by an older version of this script: add the modules it lacks (configure again).
  missing=()
  for flag in "${modules[@]}"; do
    m=${flag#-DModule_}
    m=${m%=ON}
    grep -q "^Module_$m:BOOL=ON" "$BUILD/CMakeCache.txt" || missing+=("$flag")
  done
  if [ ${#missing[@]} -gt 0 ]; then
    stamp "reconfigure start (modules added: ${missing[*]})"
    cmake "$BUILD" "${missing[@]}" >>"$WORK/logs/configure.log" 2>&1 || {
      echo "$0: configuring ITK failed, see $WORK/logs/configure.log" >&2
      exit 1
    }
    stamp "reconfigure end"
  fi
fi
if [ ! -f "$BUILD/CMakeCache.txt" ] || ! grep -q '^Module_TsallisRegistration:BOOL=ON' "$BUILD/CMakeCache.txt"; then
  system=()
  for lib in GDCM ZLIB PNG TIFF JPEG EXPAT EIGEN DOUBLECONVERSION; do
    system+=("-DITK_USE_SYSTEM_$lib=ON")
  done
  launcher=()
  if command -v ccache >/dev/null; then
    launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache -DCMAKE_C_COMPILER_LAUNCHER=ccache)
  fi
  types=()
  for t in unsigned_short signed_short double complex_float rgb_unsigned_char rgba_unsigned_char; do
    types+=("-DITK_WRAP_$t=OFF")
  done
  stamp "configure start"
  cmake -S "$ITK_SRC" -B "$BUILD" -DCMAKE_BUILD_TYPE=Release -DBUILD_SHARED_LIBS=ON -DBUILD_TESTING=OFF \
    -DBUILD_EXAMPLES=OFF -DCMAKE_CXX_STANDARD=17 -DITK_BUILD_DEFAULT_MODULES=OFF -DITK_FORBID_DOWNLOADS=ON \
    -DModule_TsallisRegistration=ON -DTsallisRegistration_WRAP_PYTHON_TESTS=ON "${modules[@]}" "${system[@]}" \
    "${launcher[@]}" -DITK_WRAP_PYTHON=ON -DITK_USE_SYSTEM_CASTXML=ON -DCASTXML_EXECUTABLE=/usr/bin/castxml \
    -DITK_USE_SYSTEM_SWIG=ON -DSWIG_EXECUTABLE=/usr/bin/swig -DPython3_EXECUTABLE="$PYTHON" \
    -DITK_WRAP_float=ON -DITK_WRAP_unsigned_char=ON "${types[@]}" "-DITK_WRAP_DIMS=2;3" \
    >"$WORK/logs/configure.log" 2>&1 || {
    echo "$0: configuring ITK failed, see $WORK/logs/configure.log" >&2
    exit 1
  }
  stamp "configure end"
fi

# CMake does not notice a .wrap file added to or removed from wrapping/ (ITK globs them): configure again then.
wrapFiles=$(cd "$MODULE/wrapping" && ls ./*.wrap | sha1sum)
if [ "$(cat "$WORK/.wrap-files" 2>/dev/null)" != "$wrapFiles" ]; then
  if [ -f "$WORK/.wrap-files" ]; then
    stamp "reconfigure start (the module's .wrap files changed)"
    cmake "$BUILD" >>"$WORK/logs/configure.log" 2>&1
    stamp "reconfigure end"
  fi
  echo "$wrapFiles" >"$WORK/.wrap-files"
fi

# 3. Build (incremental: an interrupted build continues).
stamp "build start jobs=$JOBS"
if ! cmake --build "$BUILD" -j "$JOBS" >>"$WORK/logs/build.log" 2>&1; then
  stamp "build failed"
  echo "$0: the ITK build failed, see the end of $WORK/logs/build.log" >&2
  exit 1
fi
stamp "build end"

# 4. The module's Python tests, registered with CTest in the wrapped build.
stamp "test start"
set +e # a failing test must still reach the lines below
ctest --test-dir "$BUILD/Wrapping/Modules/TsallisRegistration/test" --output-on-failure -j "$JOBS" |
  tee "$WORK/logs/python-tests.log"
status=${PIPESTATUS[0]}
set -e
stamp "test end status=$status"
echo "$0: stage time summed over the runs in $WORK/timings.log: $(summed_time)"
echo "$0: Python: PYTHONPATH=$BUILD/Wrapping/Generators/Python $PYTHON -c 'import itk'"
exit "$status"
