#!/bin/bash
# Builds a minimal ITK from a given source and builds and tests the module against it in the two ITK-tree
# configurations, with ITK_LEGACY_REMOVE=ON and ITK_FUTURE_LEGACY_REMOVE=ON (as ITK's own CI builds remote modules):
#   external: against the ITK build tree (ITKModuleExternal);
#   remote:   inside ITK's own build, enabled the way ITK users enable it: TsallisRegistration.remote.cmake copied to
#             Modules/Remote/ and -DModule_TsallisRegistration=ON (itk_fetch_module clones the module, here from a
#             local clone at the current commit instead of its public repository);
#   install:  the install tree of that ITK build used by examples/ through
#             find_package(ITK COMPONENTS TsallisRegistration) (utilities/check-install.sh --itk).
# In external and remote it runs the unit, tool, example and registration tests (ctest; not the long "validation"
# studies, nor the Python test, which needs a wrapped ITK).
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
# nice -n 19. LIST is a comma-separated subset of itk,external,remote,install (default: all four, in that order;
# a later phase needs the earlier ITK build).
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
  sed -n '2,30p' "$0" | sed 's/^# \{0,1\}//' >&2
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

echo "$0: phases $phases done for $ITK_DESCRIPTION; summary in $LOGS/summary.txt, times in $LOGS/times.txt"
exit
}
