# Tests of frontends/loop/: one executable per *_test.cpp. Suites named *Kitti read
# ../shared/data and are labelled realdata; the rest are unit.
file(GLOB loop_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
foreach(src ${loop_tests})
  get_filename_component(name ${src} NAME_WE)
  fieldslam_add_test(frontends_loop_${name} SOURCES ${src} LIBS fieldslam::frontends_loop
                     fieldslam::frontends_visual fieldslam::io fieldslam::sim LABEL unit
                     GROUPS realdata "*Kitti.*")
endforeach()
