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
  # The image and transform I/O that the tool and the examples need are test dependencies here, so the tool and the
  # examples are built with the tests that run them (against an installed ITK the top-level build adds them). Like
  # any ITK program they find ITK with those modules and register its I/O factories (without that no reader is
  # found: CMake/TsallisRegistrationUseITK.cmake); inside ITK's own build through ITK's internal ITKConfig.cmake, as
  # itk_module_examples() does.
  if(ITK_SOURCE_DIR)
    set(ITK_DIR ${ITK_BINARY_DIR}/CMakeTmp)
  endif()
  set(_tr_program_components ${ITK_MODULE_TsallisRegistration-Test_DEPENDS})
  list(REMOVE_ITEM _tr_program_components TsallisRegistration)
  find_package(ITK REQUIRED COMPONENTS ${_tr_program_components})
  include(${CMAKE_CURRENT_SOURCE_DIR}/../CMake/TsallisRegistrationUseITK.cmake)
  tsallis_registration_use_itk()
  if(ITK_SOURCE_DIR)
    unset(ITK_DIR)
  endif()
  if(TsallisRegistration_BUILD_APPLICATIONS)
    add_subdirectory(${CMAKE_CURRENT_SOURCE_DIR}/../apps ${CMAKE_CURRENT_BINARY_DIR}/../apps)
  endif()
  add_subdirectory(${CMAKE_CURRENT_SOURCE_DIR}/../examples ${CMAKE_CURRENT_BINARY_DIR}/../examples)
  # The tool's tests link GoogleTest themselves. ITK's own GoogleTest defines GTest::gtest; with
  # ITK_USE_SYSTEM_GOOGLETEST, ITKModuleExternal (5.4) loads none, and the system's is found here.
  if(NOT TARGET GTest::gtest)
    find_package(GTest REQUIRED)
  endif()
else()
  set(TsallisRegistration_TEST_LIBRARIES TsallisRegistration ${ITK_LIBRARIES})
endif()

# gtest_discover_tests() of the tool's tests below. Inside ITK's own build, and against an ITK 6 build tree, ITK has
# included GoogleTest in another directory: the function is defined but the path of its discovery script is not set
# here, and the tests would be "TsallisToolTests_NOT_BUILT".
include(GoogleTest)

set(TsallisRegistrationUnitTests_DEFAULT_SRCS
  itkTsallisEntropyGTest.cxx
  itkTsallisMutualInformationImageToImageMetricv4GTest.cxx
  itkHillClimbingOptimizerv4GTest.cxx
  itkHalfCircleOverlapModelGTest.cxx
  itkTsallisPreprocessingGTest.cxx
  itkTsallisMetricFactoryGTest.cxx
  itkRegistrationQualityCheckGTest.cxx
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
    tsallisMalformedInputGTest.cxx
    tsallisStudyRunnerGTest.cxx
    tsallisCorpusPhantomsGTest.cxx
    tsallisFuzzRegressionsGTest.cxx
    )
  add_executable(TsallisToolTests ${TsallisToolTests_SRCS})
  target_link_libraries(TsallisToolTests PRIVATE TsallisTool TsallisFigures TsallisFuzzEntries ${ITK_LIBRARIES}
                                                 GTest::gtest GTest::gtest_main)
  # tsallisFuzzRegressionsGTest.cxx feeds the inputs the fuzz harnesses found through the harnesses' entry functions.
  target_compile_definitions(TsallisToolTests
                             PRIVATE TSALLIS_FUZZ_REGRESSIONS="${CMAKE_CURRENT_SOURCE_DIR}/fuzz-regressions")
  target_compile_definitions(TsallisToolTests PRIVATE ${TsallisRegistration_TEST_DATA_DEFINES})
  # tsallisMalformedInputGTest.cxx runs the built tool on malformed binary images, some of them under
  # TsallisPeakResidentMemory (a few lines of POSIX, no ITK), which measures the tool's own peak resident memory.
  add_executable(TsallisPeakResidentMemory tsallisPeakResidentMemory.cxx)
  target_compile_definitions(TsallisToolTests PRIVATE TSALLIS_TOOL="$<TARGET_FILE:tsallis>"
                             TSALLIS_PEAK_RESIDENT_MEMORY="$<TARGET_FILE:TsallisPeakResidentMemory>")
  add_dependencies(TsallisToolTests tsallis TsallisPeakResidentMemory)
  gtest_discover_tests(TsallisToolTests PROPERTIES LABELS tool DISCOVERY_TIMEOUT 60)

  # Ground-truth 3D validation on the RIRE-like phantom (CT and PET to MR, the Shannon limit of mit/nmit).
  add_executable(TsallisValidationTests tsallisValidationGTest.cxx)
  target_link_libraries(TsallisValidationTests PRIVATE TsallisTool ${ITK_LIBRARIES} GTest::gtest GTest::gtest_main)
  target_compile_definitions(TsallisValidationTests PRIVATE ${TsallisRegistration_TEST_DATA_DEFINES})
  # The QA tests run the built tool for its exit status (--fail-on-suspect).
  target_compile_definitions(TsallisValidationTests PRIVATE TSALLIS_TOOL="$<TARGET_FILE:tsallis>")
  add_dependencies(TsallisValidationTests tsallis)
  gtest_discover_tests(TsallisValidationTests PROPERTIES LABELS registration TIMEOUT 900 DISCOVERY_TIMEOUT 60)

  # The corner error between two transform files, for results of other tools (utilities/compare-peers.sh).
  add_executable(TsallisCornerError TsallisCornerError.cxx)
  target_link_libraries(TsallisCornerError PRIVATE TsallisTool ${ITK_LIBRARIES})
  # The capture-range study's random starts as transform files, for other tools (utilities/compare-peers.sh).
  add_executable(TsallisCaptureStarts TsallisCaptureStarts.cxx)
  target_link_libraries(TsallisCaptureStarts PRIVATE TsallisTool ${ITK_LIBRARIES})
  # Its starts are the capture-range study's own (a 2-registration study on a phantom), and bad input is refused.
  if(TARGET tsallis)
    add_test(NAME tsallis.capture-starts.same-as-the-study
      COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/CheckCaptureStarts.sh $<TARGET_FILE:tsallis>
              $<TARGET_FILE:TsallisCaptureStarts> ${CMAKE_CURRENT_BINARY_DIR}/capture-starts)
    set_tests_properties(tsallis.capture-starts.same-as-the-study PROPERTIES LABELS tool TIMEOUT 300)
  endif()
endif()

# The tool's error contract, end to end: each test runs the built tsallis binary once on a bad command line or bad
# input (fixtures written by CheckToolCommand.cmake) and checks the exit code, the one-line message, and that
# nothing was written or overwritten. Label "tool".
if(TARGET tsallis)
  function(tsallis_cli_test name rc pattern)
    cmake_parse_arguments(CLI "MULTILINE" "" "ARGS;ABSENT;PRESERVE" ${ARGN})
    set(oneLine ON)
    if(CLI_MULTILINE)
      set(oneLine OFF)
    endif()
    add_test(NAME tsallis.cli.${name}
      COMMAND ${CMAKE_COMMAND} -DTOOL=$<TARGET_FILE:tsallis>
              -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/cli/${name}
              "-DARGS=${CLI_ARGS}" -DEXPECT_RC=${rc} "-DEXPECT_STDERR=${pattern}" -DONE_LINE=${oneLine}
              "-DEXPECT_ABSENT=${CLI_ABSENT}" "-DPRESERVE=${CLI_PRESERVE}"
              -P ${CMAKE_CURRENT_SOURCE_DIR}/CheckToolCommand.cmake)
    set_tests_properties(tsallis.cli.${name} PROPERTIES LABELS tool TIMEOUT 180)
  endfunction()

  # The version is the project's, as the package and its CMake version file give it.
  add_test(NAME tsallis.cli.version COMMAND tsallis --version)
  string(REPLACE "." "\\." _tr_version_regex "${TsallisRegistration_MODULE_VERSION}")
  set_tests_properties(tsallis.cli.version PROPERTIES LABELS tool
    PASS_REGULAR_EXPRESSION "^tsallis ${_tr_version_regex}\n$")

  tsallis_cli_test(no-command 2 "^Usage: tsallis <command>" MULTILINE)
  tsallis_cli_test(unknown-command 2 "^tsallis: unknown command 'bogus'" ARGS bogus)
  tsallis_cli_test(unknown-option 2 "^tsallis register: unknown option '--colour'"
    ARGS register --fixed @grad2d.nrrd --moving @grad2d.nrrd --output-transform @out.tfm --colour red
    ABSENT @out.tfm)
  tsallis_cli_test(missing-argument 2 "^tsallis register: --moving is required"
    ARGS register --fixed @grad2d.nrrd --output-transform @out.tfm)
  tsallis_cli_test(missing-value 2 "^tsallis register: --bins needs a value"
    ARGS register --fixed @grad2d.nrrd --moving @grad2d.nrrd --output-transform @out.tfm --bins)
  tsallis_cli_test(missing-file 2 "^tsallis register: cannot read image '[^']*missing.nii.gz': no such file"
    ARGS register --fixed @missing.nii.gz --moving @grad2d.nrrd --output-transform @out.tfm ABSENT @out.tfm)
  tsallis_cli_test(unreadable-file 2 "^tsallis register: cannot read image '[^']*junk.nii.gz'"
    ARGS register --fixed @grad2d.nrrd --moving @junk.nii.gz --output-transform @out.tfm ABSENT @out.tfm)
  # MetaIO only prints that the data stop early, above the message, and returns the image: refused, one line.
  tsallis_cli_test(truncated-metaimage 2
    "^tsallis register: cannot read image '[^']*truncated.mha': its data stop before the end its header gives \\(MetaImage: M_ReadElementsData: data not read completely ideal = 1024 : actual = 64\\)"
    ARGS register --fixed @grad2d.nrrd --moving @truncated.mha --output-transform @out.tfm ABSENT @out.tfm
    PRESERVE @truncated.mha)
  tsallis_cli_test(zero-spacing 2
    "^tsallis register: cannot read image '[^']*zero-spacing.mha': its spacing along axis 0 is 0; spacings must be finite numbers greater than 0"
    ARGS register --fixed @zero-spacing.mha --moving @grad2d.nrrd --output-transform @out.tfm ABSENT @out.tfm)
  tsallis_cli_test(negative-spacing 2
    "^tsallis register: cannot read image '[^']*negative-spacing.mha': its spacing along axis 1 is -0.5"
    ARGS register --fixed @grad2d.nrrd --moving @negative-spacing.mha --output-transform @out.tfm ABSENT @out.tfm)
  tsallis_cli_test(singular-direction 2
    "^tsallis register: cannot read image '[^']*singular-direction.mha': its direction cosines are not invertible"
    ARGS register --fixed @grad2d.nrrd --moving @singular-direction.mha --output-transform @out.tfm ABSENT @out.tfm)
  # Malformed text-format inputs (the binary formats' cases are in tsallisMalformedInputGTest.cxx): refused before
  # ITK reads a NaN spacing as 1 or MetaIO prints "No such file or directory" for a header it cannot parse.
  foreach(_tr_ext nii nii.gz mha mhd nrrd png jpg tif bmp)
    tsallis_cli_test(empty-${_tr_ext} 2
      "^tsallis register: cannot read image '[^']*empty.${_tr_ext}': the file is empty \\(0 bytes\\)"
      ARGS register --fixed @grad2d.nrrd --moving @empty.${_tr_ext} --output-transform @out.tfm
      ABSENT @out.tfm PRESERVE @empty.${_tr_ext} @grad2d.nrrd)
  endforeach()
  tsallis_cli_test(mhd-short-raw 2
    "^tsallis register: cannot read image '[^']*short-raw.mhd': its data stop before the end its header gives \\(MetaImage: M_ReadElementsData: data not read completely ideal = 1024 : actual = 64\\)"
    ARGS register --fixed @grad2d.nrrd --moving @short-raw.mhd --output-transform @out.tfm ABSENT @out.tfm
    PRESERVE @short-raw.mhd @short-raw.raw)
  tsallis_cli_test(mhd-missing-raw 2
    "^tsallis register: cannot read image '[^']*missing-raw.mhd': its data file 'missing-raw.raw' \\(ElementDataFile\\) does not exist"
    ARGS register --fixed @missing-raw.mhd --moving @grad2d.nrrd --output-transform @out.tfm ABSENT @out.tfm
    PRESERVE @missing-raw.mhd)
  tsallis_cli_test(truncated-nrrd 2
    "^tsallis register: cannot read image '[^']*truncated.nrrd': it is truncated or corrupt \\(.*NRRD: fread got only 64 1-sized things, not 1024"
    ARGS register --fixed @grad2d.nrrd --moving @truncated.nrrd --output-transform @out.tfm ABSENT @out.tfm
    PRESERVE @truncated.nrrd)
  foreach(_tr_format mha nrrd)
    tsallis_cli_test(nan-spacing-${_tr_format} 2
      "^tsallis register: cannot read image '[^']*nan-spacing.${_tr_format}': its spacing along axis 0 is nan; spacings must be finite numbers greater than 0"
      ARGS register --fixed @grad2d.nrrd --moving @nan-spacing.${_tr_format} --output-transform @out.tfm
      ABSENT @out.tfm PRESERVE @nan-spacing.${_tr_format})
  endforeach()
  tsallis_cli_test(inf-spacing-mha 2
    "^tsallis register: cannot read image '[^']*inf-spacing.mha': its spacing along axis 1 is inf; spacings must be finite numbers greater than 0"
    ARGS register --fixed @inf-spacing.mha --moving @grad2d.nrrd --output-transform @out.tfm ABSENT @out.tfm
    PRESERVE @inf-spacing.mha)
  tsallis_cli_test(inf-spacing-nrrd 2
    "^tsallis register: cannot read image '[^']*inf-spacing.nrrd': its spacing along axis 1 is inf; spacings must be finite numbers greater than 0"
    ARGS register --fixed @grad2d.nrrd --moving @inf-spacing.nrrd --output-transform @out.tfm ABSENT @out.tfm
    PRESERVE @inf-spacing.nrrd)
  # Implausible geometry is refused when the header is read (issue 29): MetaIO read numbers for ever after
  # NDims = 1e308, and a spacing of 65536 mm made the cubic resampling allocate a grid 1.5 km long (9 GB).
  tsallis_cli_test(absurd-ndims 2
    "^tsallis register: cannot read image '[^']*absurd-ndims.mha': its header field NDims = 1e308 is not a whole number of dimensions from 1 to 10"
    ARGS register --fixed @grad2d.nrrd --moving @absurd-ndims.mha --output-transform @out.tfm ABSENT @out.tfm
    PRESERVE @absurd-ndims.mha)
  tsallis_cli_test(text-data-one-slice 2
    "^tsallis register: cannot read image '[^']*text-one-slice.mha': its pixel data are text \\(BinaryData is not True\\) and its last axis has one slice \\(DimSize\\), which ITK's MetaImage reader cannot read"
    ARGS register --fixed @text-one-slice.mha --moving @grad2d.nrrd --output-transform @out.tfm ABSENT @out.tfm
    PRESERVE @text-one-slice.mha)
  tsallis_cli_test(absurd-dimsize 2
    "^tsallis register: cannot read image '[^']*absurd-dimsize.mha': its header field DimSize = 32 1e308 holds '1e308', not a whole number of voxels from 1 to 2147483647"
    ARGS register --fixed @absurd-dimsize.mha --moving @grad2d.nrrd --output-transform @out.tfm ABSENT @out.tfm)
  foreach(_tr_format mha nrrd)
    tsallis_cli_test(far-spacing-${_tr_format} 2
      "^tsallis register: cannot read image '[^']*far-spacing.${_tr_format}': its field of view along axis 2 is 1.57286e\\+06 mm \\(24 voxels of 65536 mm\\), more than the 5000 mm that any image the tool reads may span \\(is the spacing in its header wrong\\?\\)"
      ARGS register --fixed @grad3d.nrrd --moving @far-spacing.${_tr_format} --output-transform @out.tfm
      ABSENT @out.tfm PRESERVE @far-spacing.${_tr_format})
  endforeach()
  # Before allocating, the images a registration makes are checked against --max-memory: the images as read (a
  # header of 4 mm but 3.2 billion voxels), the cubic-voxel copies (0.05 mm voxels of a 16 x 16 x 8 mm image).
  tsallis_cli_test(max-memory-image-as-read 2
    "^tsallis register: the fixed image '[^']*fine-grid.mha' as read \\(4000x4000x200 voxels, 11.9 GiB\\) would bring the memory that the images take to 14.9 GiB, above the limit of 1 GiB \\(--max-memory 1G\\)"
    ARGS register --fixed @fine-grid.mha --moving @grad3d.nrrd --output-transform @out.tfm --max-memory 1G
    ABSENT @out.tfm)
  tsallis_cli_test(max-memory-cubic-voxels 2
    "^tsallis register: the fixed image '[^']*grad3d.nrrd' resampled to 0.05 mm cubic voxels \\(320x320x160 voxels, 62.5 MiB\\) would bring the memory that the images take to 62.5 MiB, above the limit of 16 MiB \\(--max-memory 16M\\)"
    ARGS register --fixed @grad3d.nrrd --moving @grad3d.nrrd --output-transform @out.tfm --levels 0.05
         --max-memory 16M
    ABSENT @out.tfm)
  tsallis_cli_test(max-memory-default 2
    "^tsallis register: the moving image '[^']*huge-grid.mha' as read \\(2000000x2000000x2000000 voxels, 27.8 EiB\\) .*above the limit of [0-9.]+ [KMGT]iB \\(the default, half of the (machine|control group)'s [0-9.]+ [KMGT]iB of memory; --max-memory sets it\\)"
    ARGS register --fixed @grad3d.nrrd --moving @huge-grid.mha --output-transform @out.tfm
    ABSENT @out.tfm)
  tsallis_cli_test(clinical-max-memory 2
    "^tsallis clinical: the moving image '[^']*fine-grid.mha' as read \\(4000x4000x200 voxels, 11.9 GiB\\) would bring the memory that the images take to 14.9 GiB, above the limit of 1 GiB \\(--max-memory 1G\\)"
    ARGS clinical --manifest @fine-grid-pairs.csv --out @study --max-memory 1G --no-figures --quiet
    ABSENT @study)
  tsallis_cli_test(max-memory-bad-value 2
    "^tsallis register: --max-memory must be a memory size of at least 1 MiB such as 512 \\(MiB\\), 512M or 2G, not '12x'"
    ARGS register --fixed @grad2d.nrrd --moving @grad2d.nrrd --output-transform @out.tfm --max-memory 12x
    ABSENT @out.tfm)
  tsallis_cli_test(wrong-dimension 2 "is 2D but the moving image '[^']*grad3d.nrrd' is 3D"
    ARGS register --fixed @grad2d.nrrd --moving @grad3d.nrrd --output-transform @out.tfm ABSENT @out.tfm)
  tsallis_cli_test(q-zero 2 "^tsallis register: the entropic index q must be a number > 0, not '0'"
    ARGS register --fixed @grad2d.nrrd --moving @grad2d.nrrd --output-transform @out.tfm --metric mit:0
    ABSENT @out.tfm)
  # One measure specification: --metric and --q that disagree are refused naming both, in register and in the
  # measure lists of capture-range and clinical (a consistent pair is accepted: TsallisMetricFactory unit tests).
  tsallis_cli_test(q-conflicts-with-measure 2
    "^tsallis register: the measure 'mit:0.9' and q = 0.5 give two different entropic indices"
    ARGS register --fixed @grad2d.nrrd --moving @grad2d.nrrd --output-transform @out.tfm --metric mit:0.9 --q 0.5
    ABSENT @out.tfm)
  tsallis_cli_test(q-conflicts-with-shannon 2
    "^tsallis register: q = 0.5 conflicts with the measure 'mi', which is defined at q = 1"
    ARGS register --fixed @grad2d.nrrd --moving @grad2d.nrrd --output-transform @out.tfm --metric mi --q 0.5
    ABSENT @out.tfm)
  tsallis_cli_test(q-conflicts-in-measure-list 2
    "^tsallis capture-range: q = 0.5 conflicts with the measure 'nmi', which is defined at q = 1"
    ARGS capture-range --fixed @grad3d.nrrd --moving @grad3d.nrrd --truth @far.tfm --out @study --measures mi,nmi:0.5
    ABSENT @study)
  tsallis_cli_test(q-negative 2 "^tsallis register: --q must be a number greater than 0 and at most 1e\\+06, got .-0.5."
    ARGS register --fixed @grad2d.nrrd --moving @grad2d.nrrd --output-transform @out.tfm --metric nmit --q -0.5
    ABSENT @out.tfm)
  tsallis_cli_test(too-few-bins 2 "^tsallis register: --bins must be an integer between 2 and"
    ARGS register --fixed @grad2d.nrrd --moving @grad2d.nrrd --output-transform @out.tfm --bins 1
    ABSENT @out.tfm)
  tsallis_cli_test(unknown-metric 2 "^tsallis register: .*unknown.*'entropy'"
    ARGS register --fixed @grad2d.nrrd --moving @grad2d.nrrd --output-transform @out.tfm --metric entropy
    ABSENT @out.tfm)
  tsallis_cli_test(constant-image 2 "^tsallis register: registration failed: The fixed image is constant"
    ARGS register --fixed @const2d.nrrd --moving @grad2d.nrrd --output-transform @out.tfm --quiet
    ABSENT @out.tfm)
  tsallis_cli_test(nan-image 2 "^tsallis register: registration failed: The fixed image has a NaN intensity at index \\[10, 10\\]"
    ARGS register --fixed @nan2d.nrrd --moving @grad2d.nrrd --output-transform @out.tfm --quiet
    ABSENT @out.tfm)
  tsallis_cli_test(empty-overlap 2 "^tsallis register: registration failed: .*overlap"
    ARGS register --fixed @grad2d.nrrd --moving @grad2d.nrrd --output-transform @out.tfm --quiet
         --initial-transform @far.tfm
    ABSENT @out.tfm)
  tsallis_cli_test(output-onto-input 2 "^tsallis register: refusing to write '[^']*grad2d.nrrd' over the input"
    ARGS register --fixed @grad2d.nrrd --moving @const2d.nrrd --output-transform @grad2d.nrrd
    PRESERVE @grad2d.nrrd)
  # Every output path is checked before any work (issue 29: --output-transform into a missing directory failed only
  # after the registration): the unreadable moving image below is not even opened.
  tsallis_cli_test(output-directory-missing 2
    "^tsallis register: cannot write '[^']*nowhere/out.tfm' \\(--output-transform\\): the directory '[^']*nowhere' does not exist"
    ARGS register --fixed @grad2d.nrrd --moving @junk.nii.gz --output-transform @nowhere/out.tfm ABSENT @nowhere)
  tsallis_cli_test(output-image-under-a-file 2
    "^tsallis register: cannot write '[^']*grad2d.nrrd/r.nrrd' \\(--output-image\\): '[^']*grad2d.nrrd' is not a directory"
    ARGS register --fixed @grad2d.nrrd --moving @junk.nii.gz --output-transform @out.tfm
         --output-image @grad2d.nrrd/r.nrrd
    ABSENT @out.tfm PRESERVE @grad2d.nrrd)
  tsallis_cli_test(output-json-directory-missing 2
    "^tsallis register: cannot write '[^']*nowhere/s.json' \\(--output-json\\): the directory '[^']*nowhere' does not exist"
    ARGS register --fixed @grad2d.nrrd --moving @grad2d.nrrd --output-transform @out.tfm --output-json @nowhere/s.json
    ABSENT @out.tfm @nowhere)
  tsallis_cli_test(output-is-a-directory 2
    "^tsallis register: cannot write '[^']*' \\(--output-transform\\): it is a directory"
    ARGS register --fixed @grad2d.nrrd --moving @grad2d.nrrd --output-transform @. ABSENT @out.tfm)
  tsallis_cli_test(outputs-name-one-file 2
    "^tsallis register: --output-json '[^']*out.tfm' and --output-transform name the same file"
    ARGS register --fixed @grad2d.nrrd --moving @grad2d.nrrd --output-transform @out.tfm --output-json @./out.tfm
    ABSENT @out.tfm)
  tsallis_cli_test(phantom-out-under-a-file 2
    "^tsallis phantom: the output directory '[^']*grad2d.nrrd/phantom' cannot be created: '[^']*grad2d.nrrd' is not a directory"
    ARGS phantom --out @grad2d.nrrd/phantom PRESERVE @grad2d.nrrd)
  tsallis_cli_test(capture-range-out-under-a-file 2
    "^tsallis capture-range: --out '[^']*grad2d.nrrd/study' cannot be created: '[^']*grad2d.nrrd' is not a directory"
    ARGS capture-range --fixed @grad3d.nrrd --moving @junk.nii.gz --truth @far.tfm --out @grad2d.nrrd/study
    PRESERVE @grad2d.nrrd)
  tsallis_cli_test(clinical-out-is-a-file 2
    "^tsallis clinical: --out '[^']*grad2d.nrrd' exists and is not a directory"
    ARGS clinical --phantoms 1 --out @grad2d.nrrd PRESERVE @grad2d.nrrd)
  tsallis_cli_test(overlap-out-under-a-file 2
    "^tsallis overlap: the output directory '[^']*grad2d.nrrd/study' cannot be created: '[^']*grad2d.nrrd' is not a directory"
    ARGS overlap --out @grad2d.nrrd/study --no-figures PRESERVE @grad2d.nrrd)
  tsallis_cli_test(overlap-missing-out 2 "^tsallis overlap: --out is required" ARGS overlap)
  tsallis_cli_test(overlap-bad-q 2 "^tsallis overlap: --q must be a comma-separated list of numbers greater than 0"
    ARGS overlap --out @study --q 1,0 ABSENT @study)
  tsallis_cli_test(overlap-out-is-a-file 2 "^tsallis overlap: --out '[^']*grad2d.nrrd' exists and is not a directory"
    ARGS overlap --out @grad2d.nrrd --no-figures PRESERVE @grad2d.nrrd)
  tsallis_cli_test(phantom-bad-seed 2 "^tsallis phantom: --seed must be an integer"
    ARGS phantom --out @phantom --seed abc ABSENT @phantom)
  tsallis_cli_test(phantom-unknown-generator 2
    "^tsallis phantom: --generator: unknown phantom generator 'nope' \\(colin-rire, fuzzy, modern, inia or itk-head\\)"
    ARGS phantom --out @phantom --generator nope ABSENT @phantom)
  tsallis_cli_test(clinical-manifest-not-a-file 2 "^tsallis clinical: cannot read the manifest '/dev/null': it is not a regular file"
    ARGS clinical --manifest /dev/null --out @study ABSENT @study)
  tsallis_cli_test(capture-range-missing-truth 2 "^tsallis capture-range: --truth is required"
    ARGS capture-range --fixed @grad3d.nrrd --moving @grad3d.nrrd --out @study ABSENT @study)
  tsallis_cli_test(clinical-missing-manifest 2 "^tsallis clinical: cannot read the manifest '[^']*pairs.csv'"
    ARGS clinical --manifest @pairs.csv --out @study)
  tsallis_cli_test(report-missing-study 2 "^tsallis report: cannot read the study directory '[^']*nowhere'"
    ARGS report --out @nowhere ABSENT @nowhere)

  # Figures drawn by two processes at once on one X server (as ctest -j2 under xvfb-run does).
  add_test(NAME tsallis.figures.concurrent-processes
    COMMAND ${CMAKE_COMMAND} -DTOOL=$<TARGET_FILE:tsallis> -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/concurrent-figures
            -DROUNDS=6 -P ${CMAKE_CURRENT_SOURCE_DIR}/CheckConcurrentFigures.cmake)
  set_tests_properties(tsallis.figures.concurrent-processes PROPERTIES
    LABELS tool TIMEOUT 600 SKIP_REGULAR_EXPRESSION "skipped; run the tests under xvfb-run")

  # The README's cluster recipe on a real one-node Slurm (private munged, slurmctld and slurmd): a capture-range
  # study as a job array with --shard slurm, merged, equals the same study in one process. Skipped (77) when not
  # root or when Slurm is not installed.
  add_test(NAME tsallis.slurm.job-array
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/CheckSlurmJobArray.sh $<TARGET_FILE:tsallis>
            ${CMAKE_CURRENT_BINARY_DIR}/slurm-job-array)
  set_tests_properties(tsallis.slurm.job-array PROPERTIES LABELS tool TIMEOUT 900 SKIP_RETURN_CODE 77)
endif()

# The Python tests (wrapping/test/) need an ITK built with Python wrapping and this module, which Debian's ITK is
# not and CI does not build (utilities/build-itk-python.sh takes hours). In a standalone build they run as one
# CTest test, label Python, against the wrapped build given here; with none given the test says so and is skipped.
# (Inside a wrapped ITK build, wrapping/test/ registers them itself, one test per file.)
if(NOT COMMAND creategoogletestdriver)
  set(TsallisRegistration_PYTHON_ITK_BUILD "" CACHE PATH
      "An ITK build with Python wrapping and Module_TsallisRegistration=ON (WORK_DIR/itk-build of utilities/build-itk-python.sh) for the tests labelled Python; empty: they are skipped")
  add_test(NAME TsallisRegistration.python
    COMMAND bash ${PROJECT_SOURCE_DIR}/wrapping/test/run-python-tests.sh "${TsallisRegistration_PYTHON_ITK_BUILD}")
  set_tests_properties(TsallisRegistration.python PROPERTIES LABELS Python TIMEOUT 1800 SKIP_RETURN_CODE 77)
endif()
