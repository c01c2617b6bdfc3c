# Tests of frontends/ (filled with the code they test).
add_subdirectory(gnss)
add_subdirectory(imu)
add_subdirectory(lidar)
add_subdirectory(loop)
add_subdirectory(visual)
add_subdirectory(toy)
