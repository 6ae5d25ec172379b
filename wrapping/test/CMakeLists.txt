# The module's Python tests (pytest files), run with the wrapped build's Python. One CTest test per file, label
# "Python". With BUILD_TESTING they go through ITK's itk_python_add_test(); in a wrapped ITK built without testing
# (TsallisRegistration_WRAP_PYTHON_TESTS, see ../CMakeLists.txt) the same command runs with the same environment.
#
# The value test compares with this small C++ program, built from the same library.
itk_module_use(ITKIOImageBase ITKIOPNG)
add_executable(TsallisRegistrationPythonReference TsallisRegistrationPythonReference.cxx)
target_link_libraries(TsallisRegistrationPythonReference PRIVATE ${TsallisRegistration_LIBRARIES} ITKIOImageBase
                                                                 ITKIOPNG)

set(TsallisRegistration_PYTHON_TEST_DATA "/usr/share/doc/insighttoolkit5-examples/examples/Data"
    CACHE PATH "ITK's example data for the Python tests (BrainT1SliceBorder20.png ...)")
set(_tr_python_environment
  "TSALLIS_ITK_EXAMPLES_DATA=${TsallisRegistration_PYTHON_TEST_DATA}"
  "TSALLIS_PYTHON_REFERENCE=$<TARGET_FILE:TsallisRegistrationPythonReference>")

if(ITK_DIR)
  set(_tr_python_root "${ITK_DIR}/Wrapping/Generators/Python")
else()
  set(_tr_python_root "${ITK_BINARY_DIR}/Wrapping/Generators/Python")
endif()

foreach(file test_tsallis_api test_tsallis_values test_tsallis_registration)
  set(name TsallisRegistration.python.${file})
  set(command -m pytest -v -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/${file}.py)
  if(TARGET itkTestDriver)
    itk_python_add_test(NAME ${name} COMMAND ${command})
  else()
    add_test(NAME ${name}
      COMMAND ${CMAKE_COMMAND} -E env
              "PYTHONPATH=${_tr_python_root}:${ITK_PYTHON_PACKAGE_DIR}"
              "LD_LIBRARY_PATH=${ITK_PYTHON_PACKAGE_DIR}:$ENV{LD_LIBRARY_PATH}"
              ${Python3_EXECUTABLE} ${command}
      WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR})
    set_property(TEST ${name} APPEND PROPERTY LABELS Python)
  endif()
  set_property(TEST ${name} APPEND PROPERTY ENVIRONMENT ${_tr_python_environment})
  set_property(TEST ${name} PROPERTY TIMEOUT 900)
endforeach()
