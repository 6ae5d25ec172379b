itk_wrap_module(TsallisRegistration)
  # Base classes before their subclasses (the other .wrap files follow in alphabetical order).
  set(WRAPPER_SUBMODULE_ORDER itkOverlapSamplingImageToImageMetricv4 itkTsallisJointHistogramImageToImageMetricv4)
  itk_auto_load_submodules()
itk_end_wrap_module()

# itk_end_wrap_module() adds test/ when BUILD_TESTING is ON, as for every ITK module. A wrapped ITK built without
# testing (ITK's own wrapping tests download data) can still register this module's Python tests with CTest in
# the build: ctest --test-dir <ITK build>/Wrapping/Modules/TsallisRegistration/test
option(TsallisRegistration_WRAP_PYTHON_TESTS "Register the module's Python tests even when BUILD_TESTING is OFF" OFF)
mark_as_advanced(TsallisRegistration_WRAP_PYTHON_TESTS)
if(TsallisRegistration_WRAP_PYTHON_TESTS AND NOT BUILD_TESTING)
  enable_testing()
  add_subdirectory(test)
endif()
