# Tests of api/: the System call surface on a simulated flight (scenario).
fieldslam_add_test(api_system_test SOURCES system_test.cpp
                   LIBS fieldslam::api fieldslam::backends fieldslam::frontends fieldslam::io
                        fieldslam::eval fieldslam::sim
                   LABEL scenario FLIGHTS)
fieldslam_add_test(api_system_header_test SOURCES system_header_test.cpp LIBS fieldslam::api
                   LABEL unit)

# Every installed header compiles alone: one translation unit per header, which includes only it
# (api/ and core/ are what cmake --install puts under include/fieldslam/).
file(GLOB installed_headers RELATIVE ${PROJECT_SOURCE_DIR} CONFIGURE_DEPENDS
     ${PROJECT_SOURCE_DIR}/api/*.hpp ${PROJECT_SOURCE_DIR}/core/*.hpp)
list(FILTER installed_headers EXCLUDE REGEX "api/saved_map.hpp")  # internal, not installed
set(header_units "")
foreach(header IN LISTS installed_headers)
  string(MAKE_C_IDENTIFIER ${header} unit)
  set(unit_file ${CMAKE_CURRENT_BINARY_DIR}/header_alone/${unit}.cpp)
  file(CONFIGURE OUTPUT ${unit_file} CONTENT "#include \"${header}\"  // and nothing else\n")
  list(APPEND header_units ${unit_file})
endforeach()
add_library(api_installed_headers_alone OBJECT ${header_units})
target_link_libraries(api_installed_headers_alone PRIVATE fieldslam::api)
fieldslam_set_warnings(api_installed_headers_alone)
add_dependencies(api_system_header_test api_installed_headers_alone)

# Localization-only mode on a saved map: real KITTI scans (realdata), a simulated canal (scenario).
fieldslam_add_test(api_localization_kitti_test SOURCES localization_kitti_test.cpp
                   LIBS fieldslam::api fieldslam::io LABEL realdata)
fieldslam_add_test(api_localization_canal_test SOURCES localization_canal_test.cpp
                   LIBS fieldslam::api fieldslam::backends fieldslam::frontends fieldslam::io
                        fieldslam::eval fieldslam::sim
                   LABEL scenario FLIGHTS)
