#!/bin/bash
# Builds a minimal ITK from a given source and builds and tests the module against it in the two ITK-tree
# configurations, with ITK_LEGACY_REMOVE=ON and ITK_FUTURE_LEGACY_REMOVE=ON (as ITK's own CI builds remote modules):
#   external: against the ITK build tree (ITKModuleExternal);
#   remote:   inside ITK's own build, enabled the way ITK users enable it: TsallisRegistration.remote.cmake copied to
#             Modules/Remote/ and -DModule_TsallisRegistration=ON (itk_fetch_module clones the module, here from a
#             local clone at the current commit instead of its public repository);
#   install:  the install tree of that ITK build used by examples/ through
#             find_package(ITK COMPONENTS TsallisRegistration) (utilities/check-install.sh --itk);
#   wrap:     a second ITK build tree, WORK_DIR/wrap-build, with Python wrapping (ITK_WRAP_PYTHON=ON, Debian's CastXML
#             and SWIG, float and unsigned char pixels, dimensions 2 and 3, the module's DEPENDS and the modules of
#             its Python tests with ITKBridgeNumPy, the module from Modules/Remote as in remote), in which only
#             CastXML, igenerator and SWIG run on the module's .wrap files (and CastXML and igenerator on those of
#             the modules it depends on), without compiling ITK; it checks that each .wrap file has its .xml, .i,
#             .idx, *Python.cpp and .py (logs/wrap-check.log);
#   python:   the whole of that wrapped build, then "import itk" and the module's Python tests
#             (wrapping/test/run-python-tests.sh; hours on 2 cores).
# In external and remote it runs the unit, tool, example and registration tests (ctest; not the long "validation"
# studies, nor the Python test, which needs a wrapped ITK: phase python runs it).
#
#   utilities/check-itk-configurations.sh [--phases LIST] ITK_SOURCE WORK_DIR [JOBS]
#
# ITK_SOURCE is one of
#   - a directory holding an ITK source tree (it is copied into WORK_DIR, never written to);
#   - "debian": Debian's source of ITK 5.2.1 (apt-get source insighttoolkit5; needs a deb-src line for bookworm);
#   - a tag, branch or commit of the ITK git repository ITK_GIT_DIR (environment; a bare clone is enough, e.g.
#     ITK_GIT_DIR=/path/to/ITK.git ... v5.4.7 or ... main); the commit used is written to WORK_DIR/itk-src.commit.
# The ITK build has only the modules of itk-module.cmake's DEPENDS and TEST_DEPENDS (and what they need), uses
# Debian's libraries where Debian has them (HDF5, GDCM, zlib, PNG, TIFF, JPEG, Expat, GoogleTest, and Eigen before
# ITK 6; not double-conversion, see below), and ccache when it is installed (CCACHE_BASEDIR defaults to WORK_DIR's parent). Compiles run under
# nice -n 19. LIST is a comma-separated subset of itk,external,remote,install,wrap,python (default: the first four,
# in that order; a later phase needs the earlier ITK build; wrap needs no other phase, python needs wrap). Phases
# wrap and python need the Debian packages castxml, swig, python3-dev, python3-numpy and python3-pytest. ITK 6 asks
# for SWIG 4.3, Debian 12 has 4.1: the copy of ITK's source then gets the lower minimum and a definition of
# SWIG_Py_DECREF, and its Python modules are linked without link-time optimisation (see
# itk_wrap_source_changes below).
#
# Resumable: run the same command again after an interruption; the ITK source is extracted once, cmake and the
# builds are incremental, and phases that passed are skipped (delete WORK_DIR/stamps/PHASE to redo one). The
# module is always re-cloned at the current commit of this repository (commit first: the working tree is not used).
# WORK_DIR receives the ITK sources and build trees (several GB) and logs/: the configure, build and test logs,
# times.txt (seconds per step) and summary.txt (test counts per configuration). Nothing in the repository is written.
set -euo pipefail
# The whole script is one block, read before it runs: editing the file during a run (hours) cannot change the run.
{

phases=itk,external,remote,install
if [ "${1:-}" = "--phases" ]; then
  phases=$2
  shift 2
fi
if [ $# -lt 2 ]; then
  sed -n '2,/^set -euo/p' "$0" | sed '$d; s/^# \{0,1\}//' >&2
  exit 2
fi
SOURCE=$1
WORK=$(mkdir -p "$2" && cd "$2" && pwd)
JOBS=${3:-2}
MODULE=$(cd "$(dirname "$0")/.." && pwd)
LOGS=$WORK/logs
mkdir -p "$LOGS" "$WORK/stamps"
export CCACHE_BASEDIR=${CCACHE_BASEDIR:-$(dirname "$WORK")}
NICE="nice -n 19"
has_phase() { [[ ",$phases," == *",$1,"* ]]; }

# step NAME COMMAND...: runs COMMAND with its output in logs/NAME.log and its duration in logs/times.txt.
step() {
  local name=$1
  shift
  local start=$SECONDS
  echo "$(date -u +%H:%M:%S) $name (log: $LOGS/$name.log)"
  if ! "$@" >"$LOGS/$name.log" 2>&1; then
    echo "$(date -u +%H:%M:%S) $name FAILED after $((SECONDS - start)) s; last lines of $LOGS/$name.log:" >&2
    tail -n 30 "$LOGS/$name.log" >&2
    echo "$name $((SECONDS - start)) FAILED" >>"$LOGS/times.txt"
    exit 1
  fi
  echo "$name $((SECONDS - start))" >>"$LOGS/times.txt"
  echo "$(date -u +%H:%M:%S) $name done in $((SECONDS - start)) s"
}

# run_tests NAME DIR: the module's tests in DIR, counted in summary.txt: all but the labels Python (needs a wrapped
# ITK) and validation (the long studies). In the ITK-tree builds the unit tests come from ITK's GoogleTest driver,
# which gives them no label; the labelled ones are tool, example and registration.
run_tests() {
  local name=$1 dir=$2 rc=0
  local start=$SECONDS
  echo "$(date -u +%H:%M:%S) $name (log: $LOGS/$name.log)"
  (cd "$dir" && TSALLIS_REQUIRE_DATA=1 $NICE xvfb-run -a ctest -j "$JOBS" --output-on-failure \
    -LE '^(Python|validation)$') >"$LOGS/$name.log" 2>&1 || rc=$?
  echo "$name $((SECONDS - start))" >>"$LOGS/times.txt"
  local line
  line=$(grep -E 'tests passed, [0-9]+ tests failed out of' "$LOGS/$name.log" | tail -n 1 || true)
  local labels
  labels=$(sed -n '/^Label Time Summary:/,/^$/p' "$LOGS/$name.log" | grep -E '^[a-z]' | tr -s ' ' | paste -sd ',' - || true)
  echo "$name: ${line:-no ctest summary} [$labels] ($ITK_DESCRIPTION)" | tee -a "$LOGS/summary.txt"
  if [ "$rc" -ne 0 ]; then
    grep -E '\*\*\*Failed|\(Failed\)|\*\*\*Timeout|Not Run' "$LOGS/$name.log" >&2 || true
    exit 1
  fi
}

# --- The ITK source, extracted once into WORK/itk-src. ---
if [ ! -f "$WORK/stamps/source" ]; then
  rm -rf "$WORK/itk-src"
  if [ -d "$SOURCE" ]; then
    [ -f "$SOURCE/itkVersion.cmake" ] || { echo "$0: $SOURCE is not an ITK source tree" >&2; exit 2; }
    cp -a "$SOURCE" "$WORK/itk-src"
    echo "directory $(cd "$SOURCE" && pwd)" >"$WORK/itk-src.commit"
  elif [ "$SOURCE" = debian ]; then
    (cd "$WORK" && apt-get source --download-only insighttoolkit5 >/dev/null) || {
      echo "$0: 'apt-get source insighttoolkit5' failed: add a deb-src line for bookworm (see README), apt-get update" >&2
      exit 1
    }
    mkdir "$WORK/itk-src"
    tar xf "$WORK"/insighttoolkit5_5.2.1.orig.tar.xz -C "$WORK/itk-src" --strip-components=1
    echo "debian insighttoolkit5_5.2.1.orig.tar.xz" >"$WORK/itk-src.commit"
  else
    [ -n "${ITK_GIT_DIR:-}" ] || { echo "$0: set ITK_GIT_DIR to an ITK git repository to use '$SOURCE'" >&2; exit 2; }
    commit=$(git --git-dir="$ITK_GIT_DIR" rev-parse --verify "$SOURCE^{commit}") || {
      echo "$0: '$SOURCE' is no directory, not 'debian' and no revision of $ITK_GIT_DIR" >&2
      exit 2
    }
    mkdir "$WORK/itk-src"
    git --git-dir="$ITK_GIT_DIR" archive "$commit" | tar x -C "$WORK/itk-src"
    echo "$SOURCE $commit" >"$WORK/itk-src.commit"
  fi
  touch "$WORK/stamps/source"
fi
ITK_SRC=$WORK/itk-src
ITK_VERSION=$(sed -n 's/^set(ITK_VERSION_\(MAJOR\|MINOR\|PATCH\) "\{0,1\}\([0-9a-z]*\)"\{0,1\})/\2/p' \
  "$ITK_SRC/CMake/itkVersion.cmake" | paste -sd . -)
ITK_DESCRIPTION="ITK $ITK_VERSION, $(cat "$WORK/itk-src.commit")"
echo "$ITK_DESCRIPTION" | tee "$LOGS/itk-version.txt"

# --- A copy of the module at its current commit (the ITK tree must not see build directories of the module). ---
commit=$(git -C "$MODULE" rev-parse HEAD)
rm -rf "$WORK/module-src"
git clone -q "$MODULE" "$WORK/module-src"
git -C "$WORK/module-src" checkout -q "$commit"
echo "module commit $commit" | tee -a "$LOGS/itk-version.txt"
if [ -n "$(git -C "$MODULE" status --porcelain --untracked-files=no)" ]; then
  echo "$0: note: uncommitted changes in $MODULE are not tested" >&2
fi

# --- The minimal ITK, without the module. ---
modules=""
for m in $(sed -n '/^ *DEPENDS/,/DESCRIPTION/p' "$WORK/module-src/itk-module.cmake" | grep -o 'ITK[A-Za-z0-9]*'); do
  modules="$modules -DModule_$m=ON"
done
launcher=""
if command -v ccache >/dev/null; then
  launcher="-DCMAKE_CXX_COMPILER_LAUNCHER=ccache -DCMAKE_C_COMPILER_LAUNCHER=ccache"
fi
system=""
for lib in HDF5 GDCM ZLIB PNG TIFF JPEG EXPAT GOOGLETEST; do
  system="$system -DITK_USE_SYSTEM_$lib=ON"
done
# ITK 6's headers use Eigen 3.4.90's SVD templates (BDCSVD<Matrix, Options> in itkBridgeMathSVD.h) and do not compile
# with Debian's Eigen 3.4.0, although its CMake accepts it: ITK's own Eigen there.
if [ "${ITK_VERSION%%.*}" -ge 6 ]; then
  system="$system -DITK_USE_SYSTEM_EIGEN=OFF"
else
  system="$system -DITK_USE_SYSTEM_EIGEN=ON"
fi
# Debian's double-conversion 3.2.1 declares itself 3.1.5 in its CMake file, and ITK 5.4 asks for 3.1.6: ITK's own.
system="$system -DITK_USE_SYSTEM_DOUBLECONVERSION=OFF"
generator=""
if [ ! -f "$WORK/itk-build/CMakeCache.txt" ] && command -v ninja >/dev/null; then
  generator="-G Ninja"
fi
legacy="-DITK_LEGACY_REMOVE=ON -DITK_FUTURE_LEGACY_REMOVE=ON"
itk_configure() { # the ITK build's options; extra options after them
  # shellcheck disable=SC2086
  cmake -S "$ITK_SRC" -B "$WORK/itk-build" $generator -DCMAKE_BUILD_TYPE=Release -DBUILD_SHARED_LIBS=ON \
    -DBUILD_EXAMPLES=OFF -DITK_BUILD_DEFAULT_MODULES=OFF -DITK_WRAP_PYTHON=OFF $legacy $modules $system $launcher \
    -DITK_USE_KWSTYLE=OFF -DITK_USE_CLANG_FORMAT=OFF "$@"
}

if has_phase itk && [ ! -f "$WORK/stamps/itk" ]; then
  step itk-configure itk_configure -DBUILD_TESTING=OFF -DModule_TsallisRegistration=OFF
  step itk-build $NICE cmake --build "$WORK/itk-build" -j "$JOBS"
  touch "$WORK/stamps/itk"
fi

# --- external: ITKModuleExternal against the ITK build tree. ---
if has_phase external && [ ! -f "$WORK/stamps/external" ]; then
  [ -f "$WORK/stamps/itk" ] || { echo "$0: phase external needs the itk phase" >&2; exit 1; }
  rm -rf "$WORK/external-build"
  step external-configure cmake -S "$WORK/module-src" -B "$WORK/external-build" -G Ninja \
    -DITK_DIR="$WORK/itk-build" -DCMAKE_BUILD_TYPE=Release -DBUILD_TESTING=ON
  step external-build $NICE cmake --build "$WORK/external-build" -j "$JOBS"
  run_tests external-test "$WORK/external-build"
  touch "$WORK/stamps/external"
fi

# --- remote: inside ITK's build, the same tree with the module enabled (only the module's targets are built). ---
if has_phase remote && [ ! -f "$WORK/stamps/remote" ]; then
  [ -f "$WORK/stamps/itk" ] || { echo "$0: phase remote needs the itk phase" >&2; exit 1; }
  rm -rf "$ITK_SRC/Modules/Remote/TsallisRegistration"
  sed "s|GIT_REPOSITORY .*|GIT_REPOSITORY $WORK/module-src|" "$WORK/module-src/TsallisRegistration.remote.cmake" \
    >"$ITK_SRC/Modules/Remote/TsallisRegistration.remote.cmake"
  step remote-configure itk_configure -DModule_TsallisRegistration=ON -DModule_TsallisRegistration_GIT_TAG="$commit" \
    -DBUILD_TESTING=ON
  test "$(git -C "$ITK_SRC/Modules/Remote/TsallisRegistration" rev-parse HEAD)" = "$commit"
  # Only the module's targets: BUILD_TESTING=ON also adds the tests of every other enabled module. ITK adds the
  # module's test/ (and test/ adds the tool and the examples) from its top directory, so test/all has them all.
  step remote-build $NICE cmake --build "$WORK/itk-build" -j "$JOBS" --target Modules/Remote/TsallisRegistration/test/all
  run_tests remote-test "$WORK/itk-build/Modules/Remote/TsallisRegistration/test"
  touch "$WORK/stamps/remote"
fi

# --- install: the install tree of that ITK, with the module, used by examples/. Reconfigured without testing (which
# enabled modules whose libraries only the tests need and which were not built), built, installed and used by
# examples/ through find_package(ITK COMPONENTS TsallisRegistration ...). ---
if has_phase install && [ ! -f "$WORK/stamps/install" ]; then
  [ -f "$WORK/stamps/remote" ] || { echo "$0: phase install needs the remote phase" >&2; exit 1; }
  step install-configure itk_configure -DModule_TsallisRegistration=ON -DModule_TsallisRegistration_GIT_TAG="$commit" \
    -DBUILD_TESTING=OFF
  step install-build $NICE cmake --build "$WORK/itk-build" -j "$JOBS"
  step install-check bash "$WORK/module-src/utilities/check-install.sh" --itk "$WORK/itk-build"
  grep -E '^(install|examples)' "$LOGS/install-check.log" | sed "s/^/install-check: /" | tee -a "$LOGS/summary.txt" || true
  touch "$WORK/stamps/install"
fi

# The changes phases wrap and python make to the copy of ITK's source (idempotent; each file is edited only when
# it still needs it, since an edit makes CMake configure again):
#  - ITK 6 asks for SWIG 4.3 (ITK commit 86c13a0c16: its Python base, pyBase.i, uses SWIG_Py_DECREF, new in SWIG
#    4.3) and Debian 12 has 4.1. With an older SWIG the minimum is lowered to it, enough to run SWIG on the .wrap
#    files, and pyBase.i defines SWIG_Py_DECREF as Py_DECREF (what SWIG 4.3 does without the limited API) where
#    SWIG does not, for SWIG's output to compile (python phase);
#  - ITK 6 links every wrapped Python module with link-time optimisation in Release builds (as 5.2.1 did; see
#    utilities/build-itk-python.sh): hours of linking on 2 cores for glue code that no test times, so not here.
itk_wrap_source_changes() {
  local swig_lists=$ITK_SRC/Wrapping/Generators/SwigInterface/CMakeLists.txt
  local pybase=$ITK_SRC/Wrapping/Generators/Python/PyBase/pyBase.i
  local end_wrap=$ITK_SRC/Wrapping/macro_files/itk_end_wrap_module.cmake
  local swig_min swig_have
  swig_min=$(sed -n 's/^set(swig_version_min \([0-9.]*\))$/\1/p' "$swig_lists")
  swig_have=$(swig -version | sed -n 's/^SWIG Version \([0-9.]*\).*/\1/p')
  if [ -n "$swig_min" ] && [ "$(printf '%s\n' "$swig_min" "$swig_have" | sort -V | head -n 1)" != "$swig_min" ]; then
    sed -i "s/^set(swig_version_min $swig_min)$/set(swig_version_min $swig_have) # lowered from $swig_min/" \
      "$swig_lists"
    echo "note: ITK's SWIG minimum $swig_min lowered to $swig_have (Debian's) in $swig_lists" |
      tee -a "$LOGS/summary.txt"
  fi
  if grep -q 'lowered from' "$swig_lists" && grep -q 'SWIG_Py_DECREF' "$pybase" &&
    ! grep -q 'define SWIG_Py_DECREF' "$pybase"; then
    sed -i '0,/^#include "stdlib.h"$/s//&\n#ifndef SWIG_Py_DECREF \/\/ new in SWIG 4.3\n#define SWIG_Py_DECREF Py_DECREF\n#endif/' \
      "$pybase"
    grep -q 'define SWIG_Py_DECREF' "$pybase"
    echo "note: SWIG_Py_DECREF defined as Py_DECREF in $pybase" | tee -a "$LOGS/summary.txt"
  fi
  if grep -q 'INTERPROCEDURAL_OPTIMIZATION_RELEASE' "$end_wrap" &&
    perl -0ne 'exit !/INTERPROCEDURAL_OPTIMIZATION_RELEASE\s+TRUE/' "$end_wrap"; then
    perl -0pi -e 's/(INTERPROCEDURAL_OPTIMIZATION_RELEASE\s+)TRUE/${1}FALSE/' "$end_wrap"
    echo "note: no link-time optimisation of the Python modules ($end_wrap)" | tee -a "$LOGS/summary.txt"
  fi
}

# --- wrap: a second build tree, WORK/wrap-build, of the same ITK source with Python wrapping and the module enabled
# as in remote (Modules/Remote, a clone of the current commit). Only what turns the module's .wrap files into Python
# sources runs: CastXML (and before it the igenerator inputs of the modules it depends on), then SWIG; no C++ library
# is compiled. Then every .wrap file must have its CastXML .xml and its SWIG *Python.cpp and .py. ---
wrap_modules=""
for m in $(sed -n '/^ *DEPENDS/,/TEST_DEPENDS/p' "$WORK/module-src/itk-module.cmake" | grep -o 'ITK[A-Za-z0-9]*') \
  ITKIOImageBase ITKIOPNG ITKIOMeta ITKIONIFTI ITKBridgeNumPy; do
  wrap_modules="$wrap_modules -DModule_$m=ON"
done
# Pixel types as utilities/build-itk-python.sh wraps them: float and unsigned char (ITK's IO wrapping needs it), and
# ITK's default vector types of float (ITKCommon's itkImageDuplicator.wrap needs one).
wrap_types=""
for t in unsigned_short signed_short double complex_float rgb_unsigned_char rgba_unsigned_char; do
  wrap_types="$wrap_types -DITK_WRAP_$t=OFF"
done
# ITK 6 wraps for Python's limited API by default, whose CMake component (Development.SABIModule) needs CMake 3.26;
# Debian 12 has 3.25.
wrap_configure() { # the wrapped ITK build's options
  # shellcheck disable=SC2086
  cmake -S "$ITK_SRC" -B "$WORK/wrap-build" -G Ninja -DCMAKE_BUILD_TYPE=Release -DBUILD_SHARED_LIBS=ON \
    -DBUILD_TESTING=OFF -DBUILD_EXAMPLES=OFF -DITK_BUILD_DEFAULT_MODULES=OFF $legacy \
    $wrap_modules $system $launcher -DITK_USE_KWSTYLE=OFF -DITK_USE_CLANG_FORMAT=OFF \
    -DITK_WRAP_PYTHON=ON -DITK_USE_SYSTEM_CASTXML=ON -DCASTXML_EXECUTABLE=/usr/bin/castxml \
    -DITK_USE_SYSTEM_SWIG=ON -DSWIG_EXECUTABLE=/usr/bin/swig -DPython3_EXECUTABLE=/usr/bin/python3 \
    -DITK_USE_PYTHON_LIMITED_API=OFF -DITK_WRAP_float=ON -DITK_WRAP_unsigned_char=ON $wrap_types \
    "-DITK_WRAP_DIMS=2;3" \
    -DModule_TsallisRegistration=ON -DModule_TsallisRegistration_GIT_TAG="$commit" \
    -DTsallisRegistration_WRAP_PYTHON_TESTS=ON
}

if has_phase wrap && [ ! -f "$WORK/stamps/wrap" ]; then
  for tool in castxml swig; do
    command -v $tool >/dev/null || {
      echo "$0: phase wrap needs $tool: apt-get install castxml swig python3-dev python3-numpy python3-pytest" >&2
      exit 1
    }
  done
  itk_wrap_source_changes
  # The clone of the module stays when it is at this commit already (a resumed run keeps its CastXML output).
  if [ "$(git -C "$ITK_SRC/Modules/Remote/TsallisRegistration" rev-parse HEAD 2>/dev/null)" != "$commit" ]; then
    rm -rf "$ITK_SRC/Modules/Remote/TsallisRegistration"
  fi
  sed "s|GIT_REPOSITORY .*|GIT_REPOSITORY $WORK/module-src|" "$WORK/module-src/TsallisRegistration.remote.cmake" \
    >"$ITK_SRC/Modules/Remote/TsallisRegistration.remote.cmake"
  step wrap-configure wrap_configure
  test "$(git -C "$ITK_SRC/Modules/Remote/TsallisRegistration" rev-parse HEAD)" = "$commit"
  wrap_dir=Wrapping/Modules/TsallisRegistration
  # CastXML on the module's .wrap files: Wrapping/castxml_inputs/NAME.xml.
  step wrap-castxml $NICE cmake --build "$WORK/wrap-build" -j "$JOBS" --target $wrap_dir/TsallisRegistrationCastXML
  # The wrapped types CastXML saw in each XML (the typedefs of ITK's _wrapping_ namespace, without the _Pointer
  # ones), for example itkTsallisMutualInformationImageToImageMetricv4IF2IF2; none for a .wrap file is an error.
  wrap_castxml_types() {
    local name xml members types failed=0
    for name in $(cd "$WORK/module-src/wrapping" && ls ./*.wrap | sed 's|^\./||; s|\.wrap$||'); do
      xml=$WORK/wrap-build/Wrapping/castxml_inputs/$name.xml
      members=$(grep -o '<Namespace id="[^"]*" name="_wrapping_"[^>]*members="[^"]*"' "$xml" |
        sed 's/.*members="\([^"]*\)"/\1/; s/ /|/g' || true)
      types=$(grep -oE "<Typedef id=\"[^\"]*\" name=\"[^\"]*\" type=\"[^\"]*\" context=\"(${members:-none})\"" \
        "$xml" |
        sed 's/.*name="\([^"]*\)".*/\1/' | grep -v '_Pointer$' | paste -sd ' ' - || true)
      echo "$name: $(wc -c <"$xml") bytes: ${types:-NO WRAPPED TYPE}"
      [ -n "$types" ] || failed=1
    done
    return $failed
  }
  step wrap-castxml-types wrap_castxml_types
  sed "s/^/wrap CastXML: /" "$LOGS/wrap-castxml-types.log" | tee -a "$LOGS/summary.txt"
  # igenerator turns them into SWIG's input (Wrapping/Typedefs/NAME.i, .idx, TsallisRegistration.mdx); it reads
  # the .mdx and .idx of the modules the module depends on (ITKCommon, ITKMetricsv4 ...), so their CastXML and
  # igenerator runs come first (about 520 CastXML runs).
  step wrap-igenerator $NICE cmake --build "$WORK/wrap-build" -j "$JOBS" --target $wrap_dir/TsallisRegistrationSwig
  # SWIG on each .i, with ITK's own command for it (SWIG warnings are errors there, -Werror). In ITK's build these
  # commands wait for the C++ libraries of all wrapped modules (order-only dependencies, for the link that follows),
  # which SWIG itself does not read: they are run here without them.
  wrap_swig() {
    local name out
    for name in $(cd "$WORK/module-src/wrapping" && ls ./*.wrap | sed 's|^\./||; s|\.wrap$||') TsallisRegistration; do
      out=$wrap_dir/${name}Python.cpp
      echo "== SWIG $name"
      $NICE bash -c "$(ninja -C "$WORK/wrap-build" -t commands -s "$out")" || {
        echo "SWIG FAILED for $name"
        return 1
      }
    done
  }
  step wrap-swig wrap_swig
  # Per .wrap file: its CastXML XML, its SWIG input (.i) and index (.idx, one line per wrapped type), and SWIG's
  # C++ and Python output; the count of wrapped types in the summary.
  wrap_check() {
    local name b=$WORK/wrap-build failed=0 f
    for name in $(cd "$WORK/module-src/wrapping" && ls ./*.wrap | sed 's|^\./||; s|\.wrap$||'); do
      for f in Wrapping/castxml_inputs/$name.xml Wrapping/Typedefs/$name.i Wrapping/Typedefs/$name.idx \
        $wrap_dir/${name}Python.cpp Wrapping/Generators/Python/itk/${name}Python.py; do
        [ -s "$b/$f" ] || { echo "missing: $f"; failed=1; }
      done
      echo "$name: CastXML $(wc -c <"$b/Wrapping/castxml_inputs/$name.xml" 2>/dev/null || echo 0) bytes," \
        "$(wc -l <"$b/Wrapping/Typedefs/$name.idx" 2>/dev/null || echo 0) wrapped types," \
        "SWIG $(wc -l <"$b/$wrap_dir/${name}Python.cpp" 2>/dev/null || echo 0) C++ lines," \
        "$(wc -l <"$b/Wrapping/Generators/Python/itk/${name}Python.py" 2>/dev/null || echo 0) Python lines"
    done
    return $failed
  }
  step wrap-check wrap_check
  sed "s/^/wrap: /" "$LOGS/wrap-check.log" | tee -a "$LOGS/summary.txt"
  touch "$WORK/stamps/wrap"
fi

# --- python: the whole wrapped build of phase wrap (ITK's libraries, every wrapped module's Python library, the
# module's), then the module's Python tests (wrapping/test/run-python-tests.sh) and "import itk". ---
if has_phase python && [ ! -f "$WORK/stamps/python" ]; then
  [ -f "$WORK/stamps/wrap" ] || { echo "$0: phase python needs the wrap phase" >&2; exit 1; }
  itk_wrap_source_changes
  step python-build $NICE cmake --build "$WORK/wrap-build" -j "$JOBS"
  # import itk as it is, with no numpy.bool shim (ITK 5.2 used numpy.bool, gone in numpy 1.24; 5.3 numpy.bool8; 5.4
  # and later numpy.bool_), and one of the module's classes.
  step python-import env PYTHONPATH="$WORK/wrap-build/Wrapping/Generators/Python" /usr/bin/python3 -c \
    'import itk, numpy
print("itk", itk.Version.GetITKVersion(), "numpy", numpy.__version__)
image = itk.Image[itk.F, 2]
print(itk.TsallisMutualInformationImageToImageMetricv4[image, image].New())'
  rc=0
  start=$SECONDS
  bash "$WORK/module-src/wrapping/test/run-python-tests.sh" "$WORK/wrap-build" >"$LOGS/python-test.log" 2>&1 || rc=$?
  echo "python-test $((SECONDS - start))" >>"$LOGS/times.txt"
  echo "python-test: $(tail -n 1 "$LOGS/python-test.log") ($ITK_DESCRIPTION)" | tee -a "$LOGS/summary.txt"
  [ "$rc" -eq 0 ] || exit 1
  touch "$WORK/stamps/python"
fi

echo "$0: phases $phases done for $ITK_DESCRIPTION; summary in $LOGS/summary.txt, times in $LOGS/times.txt"
exit
}
