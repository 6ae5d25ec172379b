# Short programs that read like a chapter of the ITK Software Guide. They build inside the module's build, and on
# their own as a project that uses an installed TsallisRegistration, the way an ITK user's program would:
#
#   cmake -S examples -B build-examples -DCMAKE_PREFIX_PATH=<prefix>   # find_package(TsallisRegistration)
#   cmake -S examples -B build-examples -DTsallisRegistrationExamples_USE_ITK_MODULE=ON -DITK_DIR=<ITK>
#                                          # an ITK built with Module_TsallisRegistration=ON
#   cmake --build build-examples && ctest --test-dir build-examples
#
# The tests run each example on data with a known answer and check the answer (CheckExample.cmake).
if(CMAKE_SOURCE_DIR STREQUAL CMAKE_CURRENT_SOURCE_DIR)
  cmake_minimum_required(VERSION 3.16.3)
  project(TsallisRegistrationExamples LANGUAGES C CXX)
  set(CMAKE_CXX_STANDARD 17)
  set(CMAKE_CXX_STANDARD_REQUIRED ON)
  set(_tr_example_io ITKIOImageBase ITKIOPNG ITKIONIFTI ITKIOMeta)
  include(${CMAKE_CURRENT_SOURCE_DIR}/../CMake/TsallisRegistrationUseITK.cmake)
  option(TsallisRegistrationExamples_USE_ITK_MODULE
         "Use the module as a component of an ITK built with Module_TsallisRegistration=ON" OFF)
  if(TsallisRegistrationExamples_USE_ITK_MODULE)
    find_package(ITK REQUIRED COMPONENTS TsallisRegistration ${_tr_example_io})
    tsallis_registration_use_itk()
    set(_tr_example_libraries ${ITK_LIBRARIES})
  else()
    find_package(TsallisRegistration REQUIRED)
    message(STATUS "TsallisRegistration ${TsallisRegistration_VERSION} from ${TsallisRegistration_DIR}")
    find_package(ITK REQUIRED COMPONENTS ${_tr_example_io})
    tsallis_registration_use_itk()
    set(_tr_example_libraries TsallisRegistration::TsallisRegistration ${ITK_LIBRARIES})
  endif()
  enable_testing()
else()
  set(_tr_example_libraries ${TsallisRegistration_LIBRARIES} ${ITK_LIBRARIES})
endif()

set(TsallisRegistration_EXAMPLES
  RegisterWithTsallisMetric
  TsallisMetricRotationSweep
  )
foreach(example ${TsallisRegistration_EXAMPLES})
  add_executable(${example} ${example}.cxx)
  target_link_libraries(${example} PRIVATE ${_tr_example_libraries})
endforeach()

# Known answers: ITK's T1 / PD pair misaligned by 10 degrees and (13.1, 15.9) mm about the fixed centre (ITK's
# example data, insighttoolkit5-examples), and Colin27 against a rotated copy of itself, whose every measure peaks
# at zero rotation (mricron-data).
set(TsallisRegistrationExamples_ITK_DATA "/usr/share/doc/insighttoolkit5-examples/examples/Data"
    CACHE PATH "ITK's example data (BrainT1SliceBorder20.png ...)")
set(TsallisRegistrationExamples_COLIN27 "/usr/share/mricron/templates/ch2.nii.gz"
    CACHE FILEPATH "The Colin27 T1 template")
if(BUILD_TESTING OR CMAKE_SOURCE_DIR STREQUAL CMAKE_CURRENT_SOURCE_DIR)
  set(_tr_data ${TsallisRegistrationExamples_ITK_DATA})
  add_test(NAME example.RegisterWithTsallisMetric
    COMMAND ${CMAKE_COMMAND} -DEXAMPLE=register "-DCOMMAND=$<TARGET_FILE:RegisterWithTsallisMetric>"
            "-DINPUTS=${_tr_data}/BrainT1SliceBorder20.png;${_tr_data}/BrainProtonDensitySliceR10X13Y17.png"
            -P ${CMAKE_CURRENT_SOURCE_DIR}/CheckExample.cmake)
  add_test(NAME example.TsallisMetricRotationSweep
    COMMAND ${CMAKE_COMMAND} -DEXAMPLE=sweep "-DCOMMAND=$<TARGET_FILE:TsallisMetricRotationSweep>"
            "-DINPUTS=${TsallisRegistrationExamples_COLIN27};1.1;10"
            -P ${CMAKE_CURRENT_SOURCE_DIR}/CheckExample.cmake)
  # Without the data the tests are skipped (exit 77), unless TSALLIS_REQUIRE_DATA is set in the environment.
  set_tests_properties(example.RegisterWithTsallisMetric example.TsallisMetricRotationSweep PROPERTIES
    LABELS example SKIP_RETURN_CODE 77 TIMEOUT 600)
endif()
