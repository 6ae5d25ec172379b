cmake_minimum_required(VERSION 3.16.3)
# Debian's ITKConfig runs FindHDF5, which needs the C language.
project(TsallisRegistration VERSION 1.0.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)

set(TsallisRegistration_LIBRARIES TsallisRegistration)
# The module's version, also where ITK's own build adds test/ from its top directory (there PROJECT_VERSION is ITK's).
set(TsallisRegistration_MODULE_VERSION ${PROJECT_VERSION} CACHE INTERNAL "The version of TsallisRegistration")

# ccache speeds up rebuilds when it is installed; it is never required.
find_program(TsallisRegistration_CCACHE ccache)
if(TsallisRegistration_CCACHE AND NOT CMAKE_CXX_COMPILER_LAUNCHER)
  set(CMAKE_CXX_COMPILER_LAUNCHER "${TsallisRegistration_CCACHE}")
endif()

option(TsallisRegistration_BUILD_APPLICATIONS "Build the tsallis command-line tool and its figures (needs VTK)" ON)
option(TsallisRegistration_BUILD_BENCHMARKS "Build the metric benchmark program" ON)
set(TsallisRegistration_SANITIZE "" CACHE STRING "Sanitizers for a checking build, e.g. address,undefined (empty: none)")
if(TsallisRegistration_SANITIZE)
  add_compile_options(-fsanitize=${TsallisRegistration_SANITIZE} -fno-omit-frame-pointer -fno-sanitize-recover=all)
  add_link_options(-fsanitize=${TsallisRegistration_SANITIZE})
endif()
option(TsallisRegistration_BUILD_FUZZERS
       "Build the libFuzzer harnesses of the tool's readers (apps/tsallis/fuzz/; needs clang, see utilities/fuzz.sh)" OFF)
if(TsallisRegistration_BUILD_FUZZERS)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "TsallisRegistration_BUILD_FUZZERS needs clang with libFuzzer (CMAKE_CXX_COMPILER=clang++-14)")
  endif()
  # Coverage feedback for libFuzzer in every translation unit; the harnesses link -fsanitize=fuzzer.
  add_compile_options(-fsanitize=fuzzer-no-link)
endif()

if(ITK_SOURCE_DIR)
  # 1. Inside ITK's own build tree (Modules/Remote).
  itk_module_impl()
  return()
endif()

find_package(ITK REQUIRED)
if(TsallisRegistration_BUILD_FUZZERS)
  include(${CMAKE_CURRENT_SOURCE_DIR}/CMake/TsallisRegistrationClangOnGnuITK.cmake)
endif()
find_file(TsallisRegistration_ITKModuleExternal ITKModuleExternal.cmake PATHS ${ITK_CMAKE_DIR} NO_DEFAULT_PATH)
mark_as_advanced(TsallisRegistration_ITKModuleExternal)

if(TsallisRegistration_ITKModuleExternal)
  # 2. Against an ITK build tree: ITK's external-module machinery. Its style
  # checkers (KWStyle, a pinned clang-format) are downloaded at build time when
  # enabled, which breaks offline builds; this module keeps its style with its
  # own .clang-format, so they default to off here (set them ON to use them).
  option(ITK_USE_KWSTYLE "Enable the use of KWStyle for checking coding style." OFF)
  option(ITK_USE_CLANG_FORMAT "Enable the use of clang-format for coding style formatting." OFF)
  list(APPEND CMAKE_MODULE_PATH ${ITK_CMAKE_DIR})
  include(ITKModuleExternal)
else()
  # 3. Against an installed ITK (for example Debian's libinsighttoolkit5-dev),
  # which ships no ITKModuleExternal.cmake: read the dependency list from
  # itk-module.cmake and build the library, tests and tools directly.
  include(${CMAKE_CURRENT_SOURCE_DIR}/CMake/TsallisRegistrationStandalone.cmake)
endif()
