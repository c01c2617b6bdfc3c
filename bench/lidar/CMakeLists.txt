fieldslam_add_bench(lidar_odometry_bench SOURCES lidar_odometry_bench.cpp
                    LIBS fieldslam::frontends_lidar fieldslam::io)
fieldslam_add_bench(axis_bias_bench SOURCES axis_bias_bench.cpp
                    LIBS fieldslam::frontends_lidar fieldslam::io)
