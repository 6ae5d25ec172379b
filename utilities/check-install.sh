#!/usr/bin/env bash
# Checks that the module can be picked up by other projects, from a configured and built BUILD_DIR:
#   1. cmake --install into a temporary prefix, then move the prefix elsewhere (the package must be relocatable);
#   2. configure examples/ as a project of its own against the moved prefix (find_package(TsallisRegistration)),
#      build it and run its tests, which check each example's result against a known answer;
#   3. with --deb: make the Debian package (cpack -G DEB), install it with apt, check 'tsallis --version' on the
#      PATH and build and test the examples against /usr, then remove the package again (needs root or sudo).
# With --itk, ITK_BUILD_DIR is instead an ITK build configured with Module_TsallisRegistration=ON (the module
# inside ITK): it is installed into a temporary prefix and the examples are built against that ITK with
# find_package(ITK COMPONENTS TsallisRegistration ...) and tested.
# Fails (non-zero exit) when any step fails: a broken install fails CI.
#
#   utilities/check-install.sh BUILD_DIR [--deb]
#   utilities/check-install.sh --itk ITK_BUILD_DIR
set -euo pipefail

usage() {
  echo "usage: $0 BUILD_DIR [--deb]" >&2
  echo "       $0 --itk ITK_BUILD_DIR" >&2
  exit 2
}
if [ $# -lt 1 ] || [ "$1" = "-h" ] || [ "$1" = "--help" ]; then usage; fi
SRC=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
TMP=$(mktemp -d "${TMPDIR:-/tmp}/tsallis-install.XXXXXX")
trap 'rm -rf "$TMP"' EXIT

if [ "$1" = "--itk" ]; then
  [ $# -eq 2 ] || usage
  ITK_BUILD=$(cd "$2" && pwd)
  if ! grep -q '^Module_TsallisRegistration:BOOL=ON' "$ITK_BUILD/CMakeCache.txt" 2>/dev/null; then
    echo "$0: $ITK_BUILD is not an ITK build with Module_TsallisRegistration=ON" >&2
    exit 2
  fi
  cmake --install "$ITK_BUILD" --prefix "$TMP/itk" >"$TMP/install.log"
  echo "install: ITK with the module, $(grep -c '^-- Installing' "$TMP/install.log") files into a temporary prefix"
  itkDir=$(dirname "$(find "$TMP/itk/lib/cmake" -name ITKConfig.cmake | head -n 1)")
  ls "$TMP"/itk/lib/cmake/ITK-*/Modules/TsallisRegistration.cmake
  cmake -S "$SRC/examples" -B "$TMP/examples" -DCMAKE_BUILD_TYPE=Release -DITK_DIR="$itkDir" \
    -DTsallisRegistrationExamples_USE_ITK_MODULE=ON >"$TMP/examples.configure.log" 2>&1 || {
    cat "$TMP/examples.configure.log" >&2
    exit 1
  }
  cmake --build "$TMP/examples" -j "$(nproc)" >"$TMP/examples.build.log" 2>&1 || {
    cat "$TMP/examples.build.log" >&2
    exit 1
  }
  # ITK installs its shared libraries without a run path, so in a prefix outside the loader's directories they find
  # each other (libITKIONIFTI needs libITKniftiio, for example) only through LD_LIBRARY_PATH, as for any such install.
  LD_LIBRARY_PATH="$TMP/itk/lib${LD_LIBRARY_PATH:+:$LD_LIBRARY_PATH}" TSALLIS_REQUIRE_DATA=1 \
    ctest --test-dir "$TMP/examples" --output-on-failure
  echo "install: find_package(ITK COMPONENTS TsallisRegistration) works from the ITK install tree"
  exit 0
fi

BUILD=$(cd "$1" && pwd)
DEB=0
case "${2:-}" in
  "") ;;
  --deb) DEB=1 ;;
  *) usage ;;
esac
VERSION=$(sed -n 's/^CMAKE_PROJECT_VERSION:STATIC=//p' "$BUILD/CMakeCache.txt")
if [ -z "$VERSION" ]; then
  echo "$0: $BUILD is not a configured build of the module" >&2
  exit 2
fi

# Builds and tests examples/ against the package found with the given CMAKE_PREFIX_PATH.
consumer() {
  local name=$1 prefix=$2
  cmake -S "$SRC/examples" -B "$TMP/build-$name" -DCMAKE_BUILD_TYPE=Release -DCMAKE_PREFIX_PATH="$prefix" \
    >"$TMP/$name.configure.log" 2>&1 || {
    cat "$TMP/$name.configure.log" >&2
    echo "$0: the examples do not configure against $prefix" >&2
    return 1
  }
  grep "TsallisRegistration $VERSION from" "$TMP/$name.configure.log"
  cmake --build "$TMP/build-$name" -j "$(nproc)" >"$TMP/$name.build.log" 2>&1 || {
    cat "$TMP/$name.build.log" >&2
    echo "$0: the examples do not build against $prefix" >&2
    return 1
  }
  TSALLIS_REQUIRE_DATA=1 ctest --test-dir "$TMP/build-$name" --output-on-failure
}

# 1 and 2: install, move, consume.
cmake --install "$BUILD" --prefix "$TMP/prefix" >"$TMP/install.log"
echo "install: $(grep -c '^-- Installing' "$TMP/install.log") files into a temporary prefix"
mv "$TMP/prefix" "$TMP/moved"
"$TMP/moved/bin/tsallis" --version | grep -qx "tsallis $VERSION"
consumer moved "$TMP/moved"
echo "install: the moved prefix works (tsallis $VERSION, examples built and checked)"

# 3: the Debian package.
if [ "$DEB" = 1 ]; then
  sudo=""
  if [ "$(id -u)" -ne 0 ]; then sudo=sudo; fi
  if dpkg-query -W -f='${Status}' tsallisregistration 2>/dev/null | grep -q "install ok installed"; then
    echo "$0: tsallisregistration is already installed on this machine; remove it first" >&2
    exit 1
  fi
  (cd "$BUILD" && cpack -G DEB >"$TMP/cpack.log" 2>&1) || {
    cat "$TMP/cpack.log" >&2
    exit 1
  }
  deb=$(ls "$BUILD"/tsallisregistration_"$VERSION"_*.deb)
  dpkg-deb --info "$deb" | sed -n 's/^ \(Package\|Version\|Depends\|Maintainer\):/deb: \1:/p'
  cp "$deb" "$TMP/"
  removeDeb() { DEBIAN_FRONTEND=noninteractive $sudo apt-get purge -y tsallisregistration >/dev/null 2>&1 || true; }
  trap 'removeDeb; rm -rf "$TMP"' EXIT
  DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y "$TMP/$(basename "$deb")" >"$TMP/apt.log" 2>&1 || {
    cat "$TMP/apt.log" >&2
    exit 1
  }
  command -v tsallis
  (cd "$TMP" && tsallis --version) | grep -qx "tsallis $VERSION"
  consumer deb /usr
  removeDeb
  if command -v tsallis >/dev/null; then
    echo "$0: tsallis is still on the PATH after removing the package" >&2
    exit 1
  fi
  echo "install: the Debian package installs, works and removes cleanly"
fi
