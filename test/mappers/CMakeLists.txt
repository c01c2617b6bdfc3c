# Tests of mappers/: the framework (host, registry, revisions, bad input) and the water layer.
file(GLOB FIELDSLAM_MAPPERS_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
foreach(src ${FIELDSLAM_MAPPERS_TESTS})
  get_filename_component(name ${src} NAME_WE)
  fieldslam_add_test(mappers_${name} SOURCES ${src} LIBS fieldslam::mappers fieldslam::io LABEL unit)
endforeach()
