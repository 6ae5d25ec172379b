#!/usr/bin/env bash
# Runs the module's Python tests (the pytest files beside this script) against an ITK build with Python wrapping
# and this module (utilities/build-itk-python.sh WORK_DIR builds one in WORK_DIR/itk-build), with that build's
# Python environment, as the wrapped build's own CTest tests do.
#
#   run-python-tests.sh ITK_PYTHON_BUILD [pytest arguments: test files, -k EXPR, -x ...; default all files]
#
# The standalone build runs it as the CTest test TsallisRegistration.python (label Python) with the build given by
# -DTsallisRegistration_PYTHON_ITK_BUILD; with none given, it says so and exits 77 (skipped), which is what CI
# does: CI does not build the wrapped ITK, which takes hours.
set -u
build=${1:-}
shift || true

skip() {
  echo "skipped: $*"
  exit 77
}
[ -n "$build" ] || skip "no wrapped ITK build given: configure with -DTsallisRegistration_PYTHON_ITK_BUILD=WORK_DIR/itk-build" \
  "after utilities/build-itk-python.sh WORK_DIR (hours on 2 cores; see the README's Python section)"
python_root="$build/Wrapping/Generators/Python"
if [ ! -f "$python_root/itk/__init__.py" ] || ! ls "$python_root"/itk/_TsallisRegistrationPython*.so > /dev/null 2>&1; then
  echo "error: $build is not an ITK build with Python wrapping and Module_TsallisRegistration=ON" \
    "(no $python_root/itk/_TsallisRegistrationPython.so); run utilities/build-itk-python.sh to finish it" >&2
  exit 1
fi
reference="$python_root/itk/TsallisRegistrationPythonReference"
[ -x "$reference" ] || reference=$(find "$build" -name TsallisRegistrationPythonReference -type f -perm -u+x | head -1)
if [ -z "$reference" ]; then
  echo "error: $build has no TsallisRegistrationPythonReference (the value tests' C++ program)" >&2
  exit 1
fi

python=/usr/bin/python3
[ -x "$python" ] || python=$(command -v python3)
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
cd "$here"
export PYTHONPATH="$python_root:$python_root/itk${PYTHONPATH:+:$PYTHONPATH}"
export LD_LIBRARY_PATH="$python_root/itk:$build/lib${LD_LIBRARY_PATH:+:$LD_LIBRARY_PATH}"
export TSALLIS_PYTHON_REFERENCE="$reference"
export TSALLIS_ITK_EXAMPLES_DATA="${TSALLIS_ITK_EXAMPLES_DATA:-/usr/share/doc/insighttoolkit5-examples/examples/Data}"
# Without arguments, all three test files; otherwise what the arguments say (files, -k, -x ...).
[ $# -gt 0 ] || set -- test_tsallis_api.py test_tsallis_values.py test_tsallis_registration.py
exec "$python" -m pytest -v -p no:cacheprovider "$@"
