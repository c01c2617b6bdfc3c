# The public API at IMU rate (api/system.hpp).
fieldslam_add_bench(bench_api_latest SOURCES latest_bench.cpp LIBS fieldslam::api)
