# Tests of backends/: the sliding window and its marginalization, the estimator with the
# GNSS, IMU and odometry frontends, on synthetic problems and real KITTI 00 GPS + odometry.
file(GLOB FIELDSLAM_BACKENDS_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
# Labels: the simulated flights and long runs are scenario, the runs on ../shared/data realdata,
# the rest unit; visual_tight_test mixes the two.
set(scenario_tests sim_canal_seeds_test sim_forest_lap_test sim_forest_lidar_test sim_imu_gap_test
                   sim_gnss_outage_test sim_imu_gnss_test sim_lidar_inertial_test
                   sim_stereo_imu_test visual_tight_test)
set(realdata_tests kitti_gps_fusion_test lidar_estimator_test visual_estimator_test)
set(groups_visual_tight_test GROUPS realdata "VisualTight.Euroc*:VisualTight.Kitti*")
foreach(src ${FIELDSLAM_BACKENDS_TESTS})
  get_filename_component(name ${src} NAME_WE)
  set(label unit)
  set(flights "")
  if(name IN_LIST scenario_tests)
    set(label scenario)
    set(flights FLIGHTS)
  elseif(name IN_LIST realdata_tests)
    set(label realdata)
  endif()
  fieldslam_add_test(backends_${name} SOURCES ${src}
                     LIBS fieldslam::backends fieldslam::frontends fieldslam::io fieldslam::eval
                          fieldslam::sim
                     LABEL ${label} ${flights} ${groups_${name}})
endforeach()
