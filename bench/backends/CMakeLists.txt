fieldslam_add_bench(bench_window SOURCES window_bench.cpp
                    LIBS fieldslam::backends fieldslam::frontends fieldslam::io fieldslam::sim)
