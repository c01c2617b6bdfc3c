fieldslam_add_test(frontends_lidar_test
  SOURCES
    lidar_odometry_test.cpp
    local_map_test.cpp
    map_export_test.cpp
    preprocessor_test.cpp
    real_data_test.cpp
    registration_test.cpp
    voxel_hash_map_test.cpp
  LIBS fieldslam::frontends_lidar fieldslam::io)
