fieldslam_add_bench(bench_window SOURCES window_bench.cpp
                    LIBS fieldslam::backends fieldslam::frontends fieldslam::io fieldslam::sim)
fieldslam_add_bench(bench_global_graph SOURCES global_graph_bench.cpp
                    LIBS fieldslam::backends fieldslam::frontends)
fieldslam_add_bench(bench_latency SOURCES latency_bench.cpp
                    LIBS fieldslam::backends fieldslam::frontends)
fieldslam_add_bench(bench_stream_memory SOURCES stream_memory_bench.cpp
                    LIBS fieldslam::backends fieldslam::frontends fieldslam::io fieldslam::sim)
