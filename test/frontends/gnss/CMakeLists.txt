# Tests of frontends/gnss/ (a recording estimator context, no solver).
file(GLOB FIELDSLAM_FRONTENDS_GNSS_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
foreach(src ${FIELDSLAM_FRONTENDS_GNSS_TESTS})
  get_filename_component(name ${src} NAME_WE)
  fieldslam_add_test(frontends_gnss_${name} SOURCES ${src} LIBS fieldslam::frontends LABEL unit)
endforeach()
