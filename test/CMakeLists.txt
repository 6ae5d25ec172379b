# One GoogleTest executable for the fast unit tests (label "unit"), and one for
# the registrations checked against a known ground truth (label "registration").
# Both are part of the default suite; the long studies carry the label
# "validation" and run only on request (see README).

# Inside an ITK build (or ITKModuleExternal), ITK's module system provides the
# test dependencies of itk-module.cmake (include directories and
# TsallisRegistration-Test_LIBRARIES); against an installed ITK the top-level
# build has already found them and they are in ITK_LIBRARIES.
if(COMMAND itk_module_test)
  itk_module_test()
  set(TsallisRegistration_TEST_LIBRARIES ${TsallisRegistration-Test_LIBRARIES})
else()
  set(TsallisRegistration_TEST_LIBRARIES TsallisRegistration ${ITK_LIBRARIES})
endif()

set(TsallisRegistrationUnitTests_DEFAULT_SRCS
  itkTsallisEntropyGTest.cxx
  itkTsallisMutualInformationImageToImageMetricv4GTest.cxx
  itkHillClimbingOptimizerv4GTest.cxx
  itkHalfCircleOverlapModelGTest.cxx
  itkTsallisPreprocessingGTest.cxx
  )
# A developer working on one part may build only its tests:
#   -DTsallisRegistration_UNIT_TEST_SOURCES=itkHillClimbingOptimizerv4GTest.cxx
set(TsallisRegistration_UNIT_TEST_SOURCES "" CACHE STRING "Build only these unit-test sources (empty: all)")
mark_as_advanced(TsallisRegistration_UNIT_TEST_SOURCES)
if(TsallisRegistration_UNIT_TEST_SOURCES)
  set(TsallisRegistrationUnitTests_SRCS ${TsallisRegistration_UNIT_TEST_SOURCES})
else()
  set(TsallisRegistrationUnitTests_SRCS ${TsallisRegistrationUnitTests_DEFAULT_SRCS})
endif()

set(TsallisRegistration_TEST_DATA_DEFINES
  TSALLIS_ITK_EXAMPLES_DATA="/usr/share/doc/insighttoolkit5-examples/examples/Data"
  TSALLIS_COLIN27="/usr/share/mricron/templates/ch2.nii.gz"
  )

if(COMMAND creategoogletestdriver)
  # Inside an ITK build (or ITKModuleExternal): ITK's own GoogleTest driver.
  creategoogletestdriver(TsallisRegistrationUnit "${TsallisRegistration-Test_LIBRARIES}" "${TsallisRegistrationUnitTests_SRCS}")
  target_compile_definitions(TsallisRegistrationUnitGTestDriver PRIVATE ${TsallisRegistration_TEST_DATA_DEFINES})
else()
  add_executable(TsallisRegistrationUnitTests ${TsallisRegistrationUnitTests_SRCS})
  target_link_libraries(TsallisRegistrationUnitTests PRIVATE TsallisRegistration ${ITK_LIBRARIES} GTest::gtest GTest::gtest_main)
  target_compile_definitions(TsallisRegistrationUnitTests PRIVATE ${TsallisRegistration_TEST_DATA_DEFINES})
  gtest_discover_tests(TsallisRegistrationUnitTests PROPERTIES LABELS unit DISCOVERY_TIMEOUT 60)
endif()

# Images of different dimensions are rejected at compile time with the metric's own message: this test compiles a
# program that mixes a 2D fixed and a 3D moving image and passes when the compiler prints that message.
if(NOT COMMAND creategoogletestdriver)
  set(_tsallis_includes ${ITK_INCLUDE_DIRS} ${PROJECT_SOURCE_DIR}/include ${CMAKE_BINARY_DIR}/include)
  list(TRANSFORM _tsallis_includes PREPEND "-I")
  add_test(NAME TsallisMetricRejectsMismatchedDimensions
    COMMAND ${CMAKE_CXX_COMPILER} -std=c++17 -fsyntax-only ${_tsallis_includes}
            ${CMAKE_CURRENT_SOURCE_DIR}/itkTsallisMetricDimensionMismatch.cxx)
  set_tests_properties(TsallisMetricRejectsMismatchedDimensions PROPERTIES
    PASS_REGULAR_EXPRESSION "need fixed, moving and virtual images of the same dimension"
    LABELS unit)
endif()

if(TsallisRegistration_BUILD_BENCHMARKS)
  add_executable(TsallisMetricBenchmark TsallisMetricBenchmark.cxx)
  target_link_libraries(TsallisMetricBenchmark PRIVATE ${TsallisRegistration_TEST_LIBRARIES})
  target_compile_definitions(TsallisMetricBenchmark PRIVATE ${TsallisRegistration_TEST_DATA_DEFINES})
endif()

# Tests of the command-line tool's own code (phantoms, RIRE files, studies).
if(TARGET TsallisTool)
  set(TsallisToolTests_SRCS
    tsallisToolGTest.cxx
    tsallisDicomGTest.cxx
    tsallisOverlapStudyGTest.cxx
    tsallisRegistrationGTest.cxx
    tsallisClinicalGTest.cxx
    tsallisCaptureRangeGTest.cxx
    )
  add_executable(TsallisToolTests ${TsallisToolTests_SRCS})
  target_link_libraries(TsallisToolTests PRIVATE TsallisTool TsallisFigures ${ITK_LIBRARIES} GTest::gtest GTest::gtest_main)
  target_compile_definitions(TsallisToolTests PRIVATE ${TsallisRegistration_TEST_DATA_DEFINES})
  gtest_discover_tests(TsallisToolTests PROPERTIES LABELS tool DISCOVERY_TIMEOUT 60)

  # Ground-truth 3D validation on the RIRE-like phantom (CT and PET to MR, the Shannon limit of mit/nmit).
  add_executable(TsallisValidationTests tsallisValidationGTest.cxx)
  target_link_libraries(TsallisValidationTests PRIVATE TsallisTool ${ITK_LIBRARIES} GTest::gtest GTest::gtest_main)
  target_compile_definitions(TsallisValidationTests PRIVATE ${TsallisRegistration_TEST_DATA_DEFINES})
  gtest_discover_tests(TsallisValidationTests PROPERTIES LABELS registration TIMEOUT 900 DISCOVERY_TIMEOUT 60)

  # The corner error between two transform files, for results of other tools (utilities/compare-peers.sh).
  add_executable(TsallisCornerError TsallisCornerError.cxx)
  target_link_libraries(TsallisCornerError PRIVATE TsallisTool ${ITK_LIBRARIES})
endif()
