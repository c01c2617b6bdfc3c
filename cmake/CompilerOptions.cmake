# Warnings for fieldslam's own targets only; third-party headers come in as SYSTEM.
function(fieldslam_set_warnings target)
  get_target_property(type ${target} TYPE)
  if(type STREQUAL "INTERFACE_LIBRARY")
    return()
  endif()
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic -Wconversion
                                           -Wno-sign-conversion)
  if(FIELDSLAM_WERROR)
    target_compile_options(${target} PRIVATE -Werror)
  endif()
endfunction()

# fieldslam_add_library(name folder SOURCES ...): the library target of one folder.
function(fieldslam_add_library name)
  cmake_parse_arguments(ARG "" "" "SOURCES" ${ARGN})
  add_library(fieldslam_${name} ${ARG_SOURCES})
  add_library(fieldslam::${name} ALIAS fieldslam_${name})
  # Installed, the headers live under include/fieldslam/ with the same folder names.
  target_include_directories(fieldslam_${name} PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>
                                                      $<INSTALL_INTERFACE:include/fieldslam>)
  set_target_properties(fieldslam_${name} PROPERTIES EXPORT_NAME ${name})
  target_compile_features(fieldslam_${name} PUBLIC cxx_std_17)
  fieldslam_set_warnings(fieldslam_${name})
endfunction()
