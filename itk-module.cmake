# The single list of dependencies of the module. It is read by ITK's module
# system (inside an ITK build or through ITKModuleExternal) and, for an
# installed ITK such as Debian's, by the top-level CMakeLists.txt.
get_filename_component(MY_CURRENT_DIR "${CMAKE_CURRENT_LIST_FILE}" PATH)
file(READ "${MY_CURRENT_DIR}/README.md" DOCUMENTATION)
# The description is the README's introduction (up to "Why a module"), on one
# line. ITK's itk_module() macro splits its arguments at semicolons, so none may
# remain in it.
string(FIND "${DOCUMENTATION}" "\nWhy a module" _tr_end)
string(SUBSTRING "${DOCUMENTATION}" 0 ${_tr_end} DOCUMENTATION)
string(REGEX REPLACE "^# [^\n]*\n+" "" DOCUMENTATION "${DOCUMENTATION}")
string(REGEX REPLACE "[\n>*]+" " " DOCUMENTATION "${DOCUMENTATION}")
string(REGEX REPLACE "  +" " " DOCUMENTATION "${DOCUMENTATION}")
string(REPLACE ";" "," DOCUMENTATION "${DOCUMENTATION}")
string(STRIP "${DOCUMENTATION}" DOCUMENTATION)

# The tool reads PNG and JPEG files with libpng and libjpeg and scans DICOM headers with GDCM itself
# (apps/CMakeLists.txt): ITKPNG, ITKJPEG and ITKGDCM are its direct dependencies. Inside ITK's own build only
# the listed modules' include directories reach the tool (ITK's internal ITKConfig.cmake loads no others).
itk_module(TsallisRegistration
  ENABLE_SHARED
  DEPENDS
    ITKCommon
    ITKImageFunction
    ITKImageGrid
    ITKSmoothing
    ITKTransform
    ITKMetricsv4
    ITKOptimizersv4
    ITKRegistrationMethodsv4
  TEST_DEPENDS
    ITKTestKernel
    ITKGoogleTest
    ITKImageSources
    ITKImageIntensity
    ITKDistanceMap
    ITKRegionGrowing
    ITKIOImageBase
    ITKIOPNG
    ITKIOJPEG
    ITKIOTIFF
    ITKIOBMP
    ITKIOMeta
    ITKIONIFTI
    ITKIONRRD
    ITKIOGDCM
    ITKPNG
    ITKJPEG
    ITKGDCM
    ITKIOTransformBase
    ITKIOTransformInsightLegacy
    ITKIOTransformHDF5
    ITKIOTransformMatlab
  DESCRIPTION
    "${DOCUMENTATION}"
  EXCLUDE_FROM_DEFAULT
)
