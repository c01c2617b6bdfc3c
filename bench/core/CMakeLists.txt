# core/: the PoseBus's publish cost against the run's length.
file(GLOB core_benches CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_bench.cpp)
foreach(src ${core_benches})
  get_filename_component(name ${src} NAME_WE)
  fieldslam_add_bench(bench_core_${name} SOURCES ${src} LIBS fieldslam::core)
endforeach()
