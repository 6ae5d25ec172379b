# Wheels for PyPI (itk-tsallisregistration) and the C++ build on Linux, macOS and Windows, with the reusable
# workflows ITK remote modules use. GitHub Actions cannot run on the project's own machines: this file has not been
# run; see README, "Python". The C++ job builds against ITK v5.4.7 with legacy code removed, the ITK and options
# that utilities/check-itk-configurations.sh built and tested here (with 5.2.1 and main); the Python job uses the
# action's own ITK 5.4 wheels, which were not built here.
name: Build, test, package

on: [push, pull_request]

jobs:
  cxx-build-workflow:
    uses: InsightSoftwareConsortium/ITKRemoteModuleBuildTestPackageAction/.github/workflows/build-test-cxx.yml@v5.4.3
    with:
      itk-git-tag: 'v5.4.7'
      itk-cmake-options: '-DITK_LEGACY_REMOVE:BOOL=ON -DITK_FUTURE_LEGACY_REMOVE:BOOL=ON'
      # The tool and its figures need VTK, which the ITK builds of the workflow do not have.
      cmake-options: '-DTsallisRegistration_BUILD_APPLICATIONS:BOOL=OFF'

  python-build-workflow:
    uses: InsightSoftwareConsortium/ITKRemoteModuleBuildTestPackageAction/.github/workflows/build-test-package-python.yml@v5.4.3
    with:
      cmake-options: '-DTsallisRegistration_BUILD_APPLICATIONS:BOOL=OFF'
    secrets:
      pypi_password: ${{ secrets.pypi_password }}
