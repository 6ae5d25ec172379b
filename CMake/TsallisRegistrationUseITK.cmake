# tsallis_registration_use_itk(): after find_package(ITK ...), what the module's programs (the tool, the examples,
# the tests) need from that ITK, with ITK's factories (image and transform I/O, FFT) registered in them.
#
# Before ITK 6 this is ITK_USE_FILE (UseITK.cmake). ITK 6 deprecates UseITK.cmake, and with ITK_FUTURE_LEGACY_REMOVE
# it stops with an error, for usage requirements of targets (ITK's itk_6_migration_guide.md, "Factory Registration
# with Meta-Modules"): the registration headers are generated here, and a program gets them, their
# ITK_<FACTORY>_FACTORY_REGISTER_MANAGER definitions and the include directories of header-only modules by linking
# ITK_INTERFACE_LIBRARIES and the factory meta-modules ITK::ITK<factory>. Both are appended to ITK_LIBRARIES, which
# the programs link, in the calling directory's scope.
#
# ITK 6 is told from ITK 5 by its factory meta-module ITK::ITKImageIO, not by ITK_VERSION_MAJOR: inside ITK's own
# build find_package(ITK) reads ITK's internal ITKConfig.cmake, which has no version file, and find_package then
# resets ITK_VERSION_MAJOR.
macro(tsallis_registration_use_itk)
  if(NOT TARGET ITK::ITKImageIO)
    include(${ITK_USE_FILE})
  else()
    itk_generate_factory_registration()
    list(APPEND ITK_LIBRARIES ${ITK_INTERFACE_LIBRARIES})
    foreach(_tr_factory ${ITK_FACTORY_LIST})
      if(TARGET ITK::ITK${_tr_factory})
        list(APPEND ITK_LIBRARIES ITK::ITK${_tr_factory})
      endif()
    endforeach()
    unset(_tr_factory)
    # Inside ITK's own build ITK_LIBRARIES names the imported targets of system libraries that ITK found in its
    # third-party modules' directories (ZLIB::ZLIB with ITK_USE_SYSTEM_ZLIB), which are not visible here.
    foreach(_tr_package ZLIB PNG JPEG TIFF EXPAT)
      if("${_tr_package}::${_tr_package}" IN_LIST ITK_LIBRARIES AND NOT TARGET ${_tr_package}::${_tr_package})
        find_package(${_tr_package} REQUIRED)
      endif()
    endforeach()
    unset(_tr_package)
  endif()
endmacro()
