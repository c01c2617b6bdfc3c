fieldslam_add_bench(visual_odometry_bench SOURCES visual_odometry_bench.cpp
                    LIBS fieldslam::frontends_visual fieldslam::io opencv_core)
