# The embedding example as a program of your own builds it: against the installed fieldslam.
#   cmake -S apps/examples/installed -B build-example -DCMAKE_PREFIX_PATH=/usr/local
cmake_minimum_required(VERSION 3.20)
project(embed_system LANGUAGES CXX)
find_package(fieldslam 0.1 CONFIG REQUIRED)
add_executable(embed_system ../embed_system.cpp)
target_link_libraries(embed_system PRIVATE fieldslam::api)
