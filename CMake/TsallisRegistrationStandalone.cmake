# Build of the module against an installed ITK that has no ITKModuleExternal.cmake.
# The dependencies come from itk-module.cmake, so that file stays the single list.

macro(itk_module _name)
  cmake_parse_arguments(_tr "ENABLE_SHARED;EXCLUDE_FROM_DEFAULT" "" "DEPENDS;TEST_DEPENDS;DESCRIPTION" ${ARGN})
  set(TsallisRegistration_DEPENDS ${_tr_DEPENDS})
  set(TsallisRegistration_TEST_DEPENDS ${_tr_TEST_DEPENDS})
endmacro()
include(${CMAKE_CURRENT_SOURCE_DIR}/itk-module.cmake)

# ITKGoogleTest has no libraries in an installed ITK: GoogleTest comes from find_package(GTest).
set(_tr_itk_components ${TsallisRegistration_DEPENDS})
set(_tr_itk_test_components ${TsallisRegistration_TEST_DEPENDS})
list(REMOVE_ITEM _tr_itk_test_components ITKGoogleTest)
find_package(ITK REQUIRED COMPONENTS ${_tr_itk_components} ${_tr_itk_test_components})
include(${CMAKE_CURRENT_LIST_DIR}/TsallisRegistrationUseITK.cmake)
tsallis_registration_use_itk()

set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
set(CMAKE_LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)
set(CMAKE_ARCHIVE_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)

# Installed layout (see README, "Install"): headers in include/TsallisRegistration, the library in lib, the tool in
# bin, the CMake package in lib/cmake/TsallisRegistration, README and licence in share/doc/tsallisregistration.
# Everything is found relative to the prefix, so an installed tree still works after it is moved.
option(BUILD_SHARED_LIBS "Build the TsallisRegistration library as a shared library" ON)
set(TsallisRegistration_INSTALL_INCLUDE_DIR include/TsallisRegistration)
set(TsallisRegistration_INSTALL_CMAKE_DIR lib/cmake/TsallisRegistration)
set(TsallisRegistration_INSTALL_DOC_DIR share/doc/tsallisregistration)
set(CMAKE_INSTALL_RPATH "$ORIGIN/../lib")

include(GenerateExportHeader)
add_subdirectory(src)

install(TARGETS TsallisRegistration EXPORT TsallisRegistrationTargets
  RUNTIME DESTINATION bin
  LIBRARY DESTINATION lib
  ARCHIVE DESTINATION lib
  INCLUDES DESTINATION ${TsallisRegistration_INSTALL_INCLUDE_DIR})
file(GLOB _tr_headers ${PROJECT_SOURCE_DIR}/include/*.h ${PROJECT_SOURCE_DIR}/include/*.hxx)
install(FILES ${_tr_headers} ${CMAKE_BINARY_DIR}/include/TsallisRegistrationExport.h
  DESTINATION ${TsallisRegistration_INSTALL_INCLUDE_DIR})
install(EXPORT TsallisRegistrationTargets NAMESPACE TsallisRegistration::
  DESTINATION ${TsallisRegistration_INSTALL_CMAKE_DIR})
add_library(TsallisRegistration::TsallisRegistration ALIAS TsallisRegistration)

include(CMakePackageConfigHelpers)
string(REPLACE ";" " " TsallisRegistration_CONFIG_ITK_DEPENDS "${TsallisRegistration_DEPENDS}")
configure_package_config_file(${PROJECT_SOURCE_DIR}/CMake/TsallisRegistrationConfig.cmake.in
  ${CMAKE_BINARY_DIR}/TsallisRegistrationConfig.cmake
  INSTALL_DESTINATION ${TsallisRegistration_INSTALL_CMAKE_DIR}
  PATH_VARS TsallisRegistration_INSTALL_INCLUDE_DIR)
write_basic_package_version_file(${CMAKE_BINARY_DIR}/TsallisRegistrationConfigVersion.cmake
  VERSION ${PROJECT_VERSION} COMPATIBILITY SameMajorVersion)
install(FILES ${CMAKE_BINARY_DIR}/TsallisRegistrationConfig.cmake
  ${CMAKE_BINARY_DIR}/TsallisRegistrationConfigVersion.cmake
  DESTINATION ${TsallisRegistration_INSTALL_CMAKE_DIR})
install(FILES ${PROJECT_SOURCE_DIR}/README.md ${PROJECT_SOURCE_DIR}/LICENSE
  DESTINATION ${TsallisRegistration_INSTALL_DOC_DIR})

if(NOT DEFINED BUILD_TESTING)
  set(BUILD_TESTING ON)
endif()
if(BUILD_TESTING)
  enable_testing()
endif()

if(TsallisRegistration_BUILD_APPLICATIONS)
  add_subdirectory(apps)
endif()
add_subdirectory(examples)

if(BUILD_TESTING)
  find_package(GTest REQUIRED)
  include(GoogleTest)
  add_subdirectory(test)
endif()

# Debian package (cpack -G DEB in the build directory): the tool, the library, its headers and its CMake package in
# one package. Its run-time dependencies come from dpkg-shlibdeps; the CMake package also needs ITK's headers and
# CMake files, hence libinsighttoolkit5-dev.
set(CPACK_PACKAGE_NAME tsallisregistration)
set(CPACK_PACKAGE_VENDOR "TsallisRegistration developers")
set(CPACK_PACKAGE_CONTACT "TsallisRegistration developers <tsallisregistration@users.noreply.github.com>")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY
    "Tsallis and Shannon mutual information registration for ITK (metrics, hill climber, tsallis tool)")
set(CPACK_PACKAGE_DESCRIPTION
    "An ITK module with the Tsallis mutual information and normalised Tsallis mutual information metrics for "
    "ImageRegistrationMethodv4 (q = 1 gives Shannon MI and Studholme's NMI), a multi-resolution hill-climbing "
    "optimiser, the pre-processing of Amaral-Silva et al., and the tsallis command-line tool that runs their "
    "three validation experiments.")
set(CPACK_PACKAGE_VERSION ${PROJECT_VERSION})
set(CPACK_RESOURCE_FILE_LICENSE ${PROJECT_SOURCE_DIR}/LICENSE)
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
set(CPACK_GENERATOR DEB)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_SECTION science)
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
set(CPACK_DEBIAN_PACKAGE_DEPENDS "libinsighttoolkit5-dev (>= ${ITK_VERSION_MAJOR}.${ITK_VERSION_MINOR})")
set(CPACK_DEBIAN_PACKAGE_RECOMMENDS "xvfb, xauth")
set(CPACK_DEBIAN_PACKAGE_DESCRIPTION "${CPACK_PACKAGE_DESCRIPTION_SUMMARY}\n ${CPACK_PACKAGE_DESCRIPTION}")
include(CPack)
