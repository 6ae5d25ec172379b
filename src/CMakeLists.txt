set(TsallisRegistration_SRCS
  itkTsallisEntropy.cxx
  itkTsallisInformationMeasures.cxx
  itkTsallisNearestBinKernel.cxx
  itkHalfCircleOverlapModel.cxx
  itkTsallisMetricv4Enums.cxx
  itkMultiResolutionHillClimbingRegistrationEnums.cxx
  )

# The AVX2 nearest-bin kernel must round exactly as the scalar kernel: no contraction of a * b + c into a fused
# multiply-add, whatever flags the build adds (-march=native, for example, enables FMA).
include(CheckCXXCompilerFlag)
check_cxx_compiler_flag(-ffp-contract=off TsallisRegistration_HAVE_FP_CONTRACT_OFF)
if(TsallisRegistration_HAVE_FP_CONTRACT_OFF)
  set_source_files_properties(itkTsallisNearestBinKernel.cxx PROPERTIES COMPILE_OPTIONS -ffp-contract=off)
endif()

if(COMMAND itk_module_add_library)
  itk_module_add_library(TsallisRegistration ${TsallisRegistration_SRCS})
else()
  # Against an installed ITK: the library links only the ITK modules of DEPENDS (the test dependencies are the
  # tests' own), so that the installed CMake package asks its users for no more than that.
  add_library(TsallisRegistration ${TsallisRegistration_SRCS})
  set_target_properties(TsallisRegistration PROPERTIES
    VERSION ${PROJECT_VERSION}
    SOVERSION ${PROJECT_VERSION_MAJOR})
  generate_export_header(TsallisRegistration
    EXPORT_FILE_NAME ${CMAKE_BINARY_DIR}/include/TsallisRegistrationExport.h
    EXPORT_MACRO_NAME TsallisRegistration_EXPORT
    NO_EXPORT_MACRO_NAME TsallisRegistration_HIDDEN
    STATIC_DEFINE ITK_STATIC)
  # ITK's module targets carry no include directories; the installed package adds those of the consumer's ITK.
  itk_module_config(_tr_itk ${TsallisRegistration_DEPENDS})
  list(TRANSFORM _tr_itk_INCLUDE_DIRS PREPEND "$<BUILD_INTERFACE:")
  list(TRANSFORM _tr_itk_INCLUDE_DIRS APPEND ">")
  target_include_directories(TsallisRegistration PUBLIC
    $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
    $<BUILD_INTERFACE:${CMAKE_BINARY_DIR}/include>
    ${_tr_itk_INCLUDE_DIRS}
    $<INSTALL_INTERFACE:${TsallisRegistration_INSTALL_INCLUDE_DIR}>)
  target_link_libraries(TsallisRegistration PUBLIC ${_tr_itk_LIBRARIES})
endif()

# The headers need C++17 (if constexpr, generic lambdas): every target that
# links the library compiles as C++17, also inside an ITK build whose own
# default is C++11 (its module tests are configured from ITK's top directory).
target_compile_features(TsallisRegistration PUBLIC cxx_std_17)
