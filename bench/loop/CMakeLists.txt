# Place recognition: descriptor and query time per keyframe.
file(GLOB loop_benches CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_bench.cpp)
foreach(src ${loop_benches})
  get_filename_component(name ${src} NAME_WE)
  fieldslam_add_bench(bench_loop_${name} SOURCES ${src} LIBS fieldslam::frontends_loop
                      fieldslam::frontends_visual fieldslam::io fieldslam::sim)
endforeach()
