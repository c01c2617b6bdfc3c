file(GLOB FIELDSLAM_SIM_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
foreach(src ${FIELDSLAM_SIM_TESTS})
  get_filename_component(name ${src} NAME_WE)
  fieldslam_add_test(sim_${name} SOURCES ${src}
                     LIBS fieldslam::sim fieldslam::io opencv_core opencv_features2d opencv_imgcodecs
                     LABEL unit)
endforeach()
