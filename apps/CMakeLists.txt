# The tsallis command-line tool: the project's main job. It does the I/O the
# library must not do, and draws figures with VTK (only this directory uses VTK).
find_package(VTK COMPONENTS
  ChartsCore
  CommonColor
  CommonCore
  CommonDataModel
  IOImage
  InteractionStyle
  RenderingContext2D
  RenderingContextOpenGL2
  RenderingCore
  RenderingFreeType
  RenderingGL2PSOpenGL2
  RenderingOpenGL2
  ViewsContext2D
  )
if(NOT VTK_FOUND)
  message(FATAL_ERROR "The tsallis tool draws its figures with VTK (libvtk9-dev): ${VTK_NOT_FOUND_MESSAGE}. "
                      "Configure with -DTsallisRegistration_BUILD_APPLICATIONS=OFF to build without it.")
endif()

# The paper's capture-range tables 1 and 2 as data, built into the tool for the comparison figure.
set(_tsallis_paper_csv ${CMAKE_CURRENT_SOURCE_DIR}/tsallis/data/paper_capture_range.csv)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${_tsallis_paper_csv})
file(READ ${_tsallis_paper_csv} TSALLIS_PAPER_CAPTURE_CSV)
configure_file(tsallis/tsallisPaperData.cxx.in ${CMAKE_CURRENT_BINARY_DIR}/tsallisPaperData.cxx @ONLY)

# Code shared by the subcommands and by the tests of the tool (no VTK here).
add_library(TsallisTool STATIC
  tsallis/tsallisArguments.cxx
  tsallis/tsallisErrors.cxx
  tsallis/tsallisFiles.cxx
  tsallis/tsallisDicomChecks.cxx
  tsallis/tsallisImageIO.cxx
  tsallis/tsallisPictureChecks.cxx
  tsallis/tsallisJson.cxx
  tsallis/phantom/tsallisPhantom.cxx
  tsallis/phantom/tsallisCorpusPhantoms.cxx
  tsallis/phantom/tsallisIniaPhantom.cxx
  tsallis/phantom/tsallisItkHeadPhantom.cxx
  tsallis/tsallisRire.cxx
  tsallis/tsallisOverlapStudy.cxx
  tsallis/tsallisRegistration.cxx
  tsallis/tsallisClinical.cxx
  tsallis/tsallisReport.cxx
  tsallis/tsallisCaptureRange.cxx
  tsallis/tsallisStudyRunner.cxx
  tsallis/tsallisText.cxx
  tsallis/tsallisFigureLayouts.cxx
  tsallis/qa/tsallisQualityCheck.cxx
  tsallis/qa/tsallisQualityValidation.cxx
  ${CMAKE_CURRENT_BINARY_DIR}/tsallisPaperData.cxx
  )
# The tool's parts are in folders by concern (phantom/: the phantom generators of the validation corpus).
target_include_directories(TsallisTool PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/tsallis ${CMAKE_CURRENT_SOURCE_DIR}/tsallis/phantom
                                              ${CMAKE_CURRENT_SOURCE_DIR}/tsallis/qa)
# GDCM itself (tsallisImageIO.cxx scans a series' slice headers with gdcm::Scanner, and names a truncated slice by
# reading it with GDCM's warnings on, which ITK turns off).
target_include_directories(TsallisTool PRIVATE ${ITKGDCM_INCLUDE_DIRS})
if(TARGET gdcmDSED) # a system GDCM; ITK's own GDCM links its gdcm::Reader with its ITK libraries
  target_link_libraries(TsallisTool PRIVATE gdcmDSED gdcmMSFF)
endif()
target_link_libraries(TsallisTool PUBLIC TsallisRegistration ${ITK_LIBRARIES})
# libpng and libjpeg themselves (tsallisPictureChecks.cxx decodes PNG and JPEG files before ITK reads them): the
# libraries ITK's PNG and JPEG readers use.
target_include_directories(TsallisTool PRIVATE ${ITKPNG_INCLUDE_DIRS} ${ITKJPEG_INCLUDE_DIRS})
target_link_libraries(TsallisTool PRIVATE ${ITKPNG_LIBRARIES} ${ITKJPEG_LIBRARIES})

# The entry functions of the fuzz harnesses (tsallis/fuzz/): the tool's readers fed with bytes. The tool's tests run
# them on the regression inputs of test/fuzz-regressions/; the harnesses themselves are built only with
# TsallisRegistration_BUILD_FUZZERS (clang, utilities/fuzz.sh).
add_library(TsallisFuzzEntries STATIC tsallis/fuzz/tsallisFuzzEntries.cxx)
target_include_directories(TsallisFuzzEntries PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/tsallis/fuzz)
target_link_libraries(TsallisFuzzEntries PUBLIC TsallisTool)
if(TsallisRegistration_BUILD_FUZZERS)
  add_subdirectory(tsallis/fuzz)
endif()

# Figures: the only translation unit that includes VTK.
add_library(TsallisFigures STATIC tsallis/tsallisFigures.cxx)
target_include_directories(TsallisFigures PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/tsallis)
# The figures' geometry (LayOutPanelFigure, LayOutHeatMap, ...) is in TsallisTool.
target_link_libraries(TsallisFigures PUBLIC TsallisTool PRIVATE ${VTK_LIBRARIES})
vtk_module_autoinit(TARGETS TsallisFigures MODULES ${VTK_LIBRARIES})

add_executable(tsallis
  tsallis/tsallis.cxx
  tsallis/tsallisRegisterCommand.cxx
  tsallis/phantom/tsallisPhantomCommand.cxx
  tsallis/tsallisOverlapCommand.cxx
  tsallis/tsallisClinicalCommand.cxx
  tsallis/tsallisReportCommand.cxx
  tsallis/tsallisCaptureRangeCommand.cxx
  )
target_link_libraries(tsallis PRIVATE TsallisTool TsallisFigures)
target_compile_definitions(tsallis PRIVATE TSALLIS_VERSION="${TsallisRegistration_MODULE_VERSION}")
install(TARGETS tsallis RUNTIME DESTINATION bin)
