fieldslam_add_test(frontends_lidar_test
  SOURCES
    deskew_test.cpp
    lidar_frontend_information_test.cpp
    lidar_frontend_test.cpp
    lidar_odometry_test.cpp
    local_map_test.cpp
    loop_closure_test.cpp
    map_localizer_test.cpp
    map_export_test.cpp
    preprocessor_test.cpp
    real_data_test.cpp
    registration_test.cpp
    voxel_hash_map_test.cpp
  LIBS fieldslam::frontends_lidar fieldslam::io
  LABEL unit GROUPS realdata "RealData.*")

# The odometry alone on a simulated canal flight against its ground truth.
fieldslam_add_test(frontends_lidar_sim_test
  SOURCES sim_canal_test.cpp
  LIBS fieldslam::frontends_lidar fieldslam::io fieldslam::sim
  LABEL scenario FLIGHTS)

# The odometry on a fast-turning simulated platform (2 Hz, up to 50 deg between scans).
fieldslam_add_test(frontends_lidar_fast_turn_test
  SOURCES sim_fast_turn_test.cpp
  LIBS fieldslam::frontends_lidar fieldslam::io fieldslam::sim
  LABEL scenario FLIGHTS)
