# Tests of frontends/ (filled with the code they test).
add_subdirectory(imu)
add_subdirectory(lidar)
add_subdirectory(visual)
