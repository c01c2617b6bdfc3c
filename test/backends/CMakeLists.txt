# Tests of backends/: the sliding window and its marginalization, the estimator with the
# GNSS, IMU and odometry frontends, on synthetic problems and real KITTI 00 GPS + odometry.
file(GLOB FIELDSLAM_BACKENDS_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
foreach(src ${FIELDSLAM_BACKENDS_TESTS})
  get_filename_component(name ${src} NAME_WE)
  fieldslam_add_test(backends_${name} SOURCES ${src}
                     LIBS fieldslam::backends fieldslam::io fieldslam::eval fieldslam::sim)
endforeach()
