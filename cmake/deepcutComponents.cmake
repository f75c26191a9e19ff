# deepcut's C++ adapters as CMake targets, shared by the source tree and the installed package:
# an INTERFACE target carrying deepcut::deepcut, the peer library and C++17.
#
#   deepcut_openimageio_target(<name> IMPORTED|"")  include/deepcut/oiio.hpp + OpenImageIO
#   deepcut_openexr_target(<name> IMPORTED|"")      include/deepcut/openexr.hpp + OpenEXR
#
# Each sets deepcut_<Peer>_FOUND in the caller's scope and defines <name> only when the peer
# library is found.

# Debian 12's OpenImageIO package names /usr/include/opencv4 in its targets without depending
# on OpenCV; CMake refuses targets with missing include directories, so drop those.
function(_deepcut_drop_missing_includes target)
  foreach(_property INTERFACE_INCLUDE_DIRECTORIES INTERFACE_SYSTEM_INCLUDE_DIRECTORIES)
    get_target_property(_dirs ${target} ${_property})
    if(_dirs)
      set(_kept "")
      foreach(_dir IN LISTS _dirs)
        if(EXISTS "${_dir}" OR _dir MATCHES "\\$<")
          list(APPEND _kept "${_dir}")
        endif()
      endforeach()
      set_target_properties(${target} PROPERTIES ${_property} "${_kept}")
    endif()
  endforeach()
endfunction()

function(_deepcut_adapter_target name imported)
  if(imported)
    add_library(${name} INTERFACE IMPORTED)
  else()
    add_library(${name} INTERFACE)
  endif()
  target_link_libraries(${name} INTERFACE deepcut::deepcut ${ARGN})
  target_compile_features(${name} INTERFACE cxx_std_17)
endfunction()

function(deepcut_openimageio_target name imported)
  if(NOT TARGET OpenImageIO::OpenImageIO)
    find_package(OpenImageIO CONFIG QUIET)
  endif()
  if(NOT TARGET OpenImageIO::OpenImageIO)
    set(deepcut_OpenImageIO_FOUND FALSE PARENT_SCOPE)
    return()
  endif()
  foreach(_target OpenImageIO::OpenImageIO OpenImageIO::OpenImageIO_Util)
    if(TARGET ${_target})
      _deepcut_drop_missing_includes(${_target})
    endif()
  endforeach()
  _deepcut_adapter_target(${name} "${imported}" OpenImageIO::OpenImageIO)
  set(deepcut_OpenImageIO_FOUND TRUE PARENT_SCOPE)
endfunction()

function(deepcut_openexr_target name imported)
  if(NOT TARGET OpenEXR::OpenEXR)
    find_package(OpenEXR CONFIG QUIET)
  endif()
  if(NOT TARGET OpenEXR::OpenEXR OR NOT TARGET OpenEXR::OpenEXRUtil)
    set(deepcut_OpenEXR_FOUND FALSE PARENT_SCOPE)
    return()
  endif()
  # OpenEXRUtil holds Imf::DeepImage.
  _deepcut_adapter_target(${name} "${imported}" OpenEXR::OpenEXR OpenEXR::OpenEXRUtil)
  set(deepcut_OpenEXR_FOUND TRUE PARENT_SCOPE)
endfunction()
