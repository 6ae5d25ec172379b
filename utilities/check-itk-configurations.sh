#!/bin/bash
# Builds and tests the module in the two ITK-tree configurations that an installed ITK cannot exercise:
#   1. inside ITK's own build, enabled the way ITK users enable it: TsallisRegistration.remote.cmake copied to
#      Modules/Remote/ and -DModule_TsallisRegistration=ON (itk_fetch_module clones the module, here from a local
#      clone at the current commit instead of its public repository), then the install tree of that ITK build is
#      used by examples/ through find_package(ITK COMPONENTS TsallisRegistration) (utilities/check-install.sh --itk);
#   2. against an ITK build tree (ITKModuleExternal).
# It fetches Debian's source of ITK 5.2.1 (apt-get source; needs a deb-src line), configures a minimal ITK with
# only the modules this module needs (about 1 hour to build on 2 cores), and runs the module's unit tests in both
# configurations.
#
#   utilities/check-itk-configurations.sh WORK_DIR [JOBS]
#
# WORK_DIR receives the ITK sources and build trees (several GB); nothing in the repository is written.
set -euo pipefail

if [ $# -lt 1 ]; then
  echo "usage: $0 WORK_DIR [JOBS]" >&2
  exit 2
fi
WORK=$(mkdir -p "$1" && cd "$1" && pwd)
JOBS=${2:-2}
MODULE=$(cd "$(dirname "$0")/.." && pwd)

cd "$WORK"
if [ ! -d InsightToolkit-5.2.1 ]; then
  if ! apt-get source --download-only insighttoolkit5 >/dev/null; then
    echo "$0: 'apt-get source insighttoolkit5' failed: add a deb-src line for bookworm (see README) and run apt-get update" >&2
    exit 1
  fi
  tar xf insighttoolkit5_5.2.1.orig.tar.xz
fi

# A copy of the module at its current commit (the ITK tree must not see build directories of the module).
rm -rf module-src
git clone -q "$MODULE" module-src
commit=$(git -C module-src rev-parse HEAD)
# ITK's remote-module file, pointing at that clone.
rm -rf InsightToolkit-5.2.1/Modules/External/TsallisRegistration InsightToolkit-5.2.1/Modules/Remote/TsallisRegistration
sed "s|GIT_REPOSITORY .*|GIT_REPOSITORY $WORK/module-src|" module-src/TsallisRegistration.remote.cmake \
  >InsightToolkit-5.2.1/Modules/Remote/TsallisRegistration.remote.cmake

modules=""
for m in $(sed -n '/DEPENDS/,/DESCRIPTION/p' module-src/itk-module.cmake | grep -o 'ITK[A-Za-z0-9]*'); do
  modules="$modules -DModule_$m=ON"
done
launcher=""
if command -v ccache >/dev/null; then
  launcher="-DCMAKE_CXX_COMPILER_LAUNCHER=ccache -DCMAKE_C_COMPILER_LAUNCHER=ccache"
fi
system=""
for lib in HDF5 GDCM ZLIB PNG TIFF JPEG EXPAT EIGEN DOUBLECONVERSION; do
  system="$system -DITK_USE_SYSTEM_$lib=ON"
done

# ITK itself, without the module: the libraries both configurations use.
cmake -S InsightToolkit-5.2.1 -B itk-build -DCMAKE_BUILD_TYPE=Release -DBUILD_SHARED_LIBS=ON -DBUILD_TESTING=OFF \
  -DBUILD_EXAMPLES=OFF -DITK_BUILD_DEFAULT_MODULES=OFF -DModule_TsallisRegistration=OFF $modules $system $launcher \
  >itk-configure.log
cmake --build itk-build -j "$JOBS" >itk-build.log

# 2. ITKModuleExternal against the ITK build tree.
cmake -S module-src -B external-build -DITK_DIR="$WORK/itk-build" -DCMAKE_BUILD_TYPE=Release >external-configure.log
cmake --build external-build -j "$JOBS" >external-build.log
(cd external-build && ctest -j "$JOBS" --output-on-failure)

# 1. Inside ITK's build: the same tree with the module enabled (only the module's targets are built).
cmake itk-build -DModule_TsallisRegistration=ON -DModule_TsallisRegistration_GIT_TAG="$commit" -DBUILD_TESTING=ON \
  -DITK_USE_KWSTYLE=OFF -DITK_USE_CLANG_FORMAT=OFF >itk-module-configure.log
test "$(git -C InsightToolkit-5.2.1/Modules/Remote/TsallisRegistration rev-parse HEAD)" = "$commit"
# Only the module's targets: BUILD_TESTING=ON also adds the tests of every other enabled module.
cmake --build itk-build -j "$JOBS" --target TsallisRegistrationUnitGTestDriver TsallisMetricBenchmark itkTestDriver \
  >itk-module-build.log
(cd itk-build/Modules/Remote/TsallisRegistration/test && ctest -j "$JOBS" --output-on-failure)
# The install tree of that ITK: reconfigured without testing (which enabled modules whose libraries only the tests
# need and which were not built), with the module and the image I/O the examples use, built, then installed and
# used by examples/ through find_package(ITK COMPONENTS TsallisRegistration ...).
cmake itk-build -DBUILD_TESTING=OFF -DModule_ITKIOPNG=ON -DModule_ITKIONIFTI=ON -DModule_ITKIOMeta=ON \
  >itk-install-configure.log
cmake --build itk-build -j "$JOBS" >itk-install-build.log
bash "$MODULE/utilities/check-install.sh" --itk "$WORK/itk-build"

echo "$0: both ITK-tree configurations built and passed their tests"
