# The fuzz build compiles with clang against an ITK built with g++. Debian's ITK 5.2 installs the
# itk_compiler_detection.h that CMake generated for g++ alone ("#error Unsupported compiler" for any other); ITK
# built from source generates one for its own compiler. When the installed header knows no clang, a copy that reads
# clang as the g++ the header was made for (its feature tests evaluated for GCC 12) is included before every
# translation unit; its include guard then skips the installed one.
find_file(TsallisRegistration_ITK_COMPILER_DETECTION itk_compiler_detection.h PATHS ${ITK_INCLUDE_DIRS} NO_DEFAULT_PATH)
mark_as_advanced(TsallisRegistration_ITK_COMPILER_DETECTION)
if(NOT TsallisRegistration_ITK_COMPILER_DETECTION)
  return()
endif()
file(READ ${TsallisRegistration_ITK_COMPILER_DETECTION} _detection)
if(NOT _detection MATCHES "#    error Unsupported compiler" OR _detection MATCHES "ITK_COMPILER_INFO_Clang_CXX")
  return()
endif()
get_filename_component(_itk_include ${TsallisRegistration_ITK_COMPILER_DETECTION} DIRECTORY)
file(READ ${_itk_include}/compilers/ITK_COMPILER_INFO_GNU_CXX.h _gnu)
string(REPLACE "(__GNUC__ * 100 + __GNUC_MINOR__)" "1200" _gnu "${_gnu}")
string(REPLACE "#  error This file may only be included from itk_compiler_detection.h" "" _gnu "${_gnu}")
string(REPLACE "#  if ITK_COMPILER_IS_GNU\n\n#    include \"compilers/ITK_COMPILER_INFO_GNU_CXX.h\""
               "#  if ITK_COMPILER_IS_GNU || ITK_COMPILER_IS_Clang\n${_gnu}" _detection "${_detection}")
if(NOT _detection MATCHES "ITK_COMPILER_IS_GNU \\|\\| ITK_COMPILER_IS_Clang\n")
  message(FATAL_ERROR "Cannot adapt ${TsallisRegistration_ITK_COMPILER_DETECTION} to clang")
endif()
set(_copy ${CMAKE_CURRENT_BINARY_DIR}/itk-clang/itk_compiler_detection.h)
file(WRITE ${_copy} "${_detection}")
add_compile_options(-include ${_copy})
