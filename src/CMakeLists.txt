set(TsallisRegistration_SRCS
  itkTsallisEntropy.cxx
  itkHalfCircleOverlapModel.cxx
  itkTsallisMetricv4Enums.cxx
  )

if(COMMAND itk_module_add_library)
  itk_module_add_library(TsallisRegistration ${TsallisRegistration_SRCS})
else()
  add_library(TsallisRegistration ${TsallisRegistration_SRCS})
  generate_export_header(TsallisRegistration
    EXPORT_FILE_NAME ${CMAKE_BINARY_DIR}/include/TsallisRegistrationExport.h
    EXPORT_MACRO_NAME TsallisRegistration_EXPORT
    NO_EXPORT_MACRO_NAME TsallisRegistration_HIDDEN
    STATIC_DEFINE ITK_STATIC)
  target_include_directories(TsallisRegistration PUBLIC
    $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
    $<BUILD_INTERFACE:${CMAKE_BINARY_DIR}/include>)
  target_link_libraries(TsallisRegistration PUBLIC ${ITK_LIBRARIES})
endif()

# The headers need C++17 (if constexpr, generic lambdas): every target that
# links the library compiles as C++17, also inside an ITK build whose own
# default is C++11 (its module tests are configured from ITK's top directory).
target_compile_features(TsallisRegistration PUBLIC cxx_std_17)
