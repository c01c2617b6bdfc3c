# Frontends. Every subfolder is a frontend (api/ is the interface and the registry): one with a
# CMakeLists.txt of its own is the target fieldslam::frontends_<folder> (lidar/, visual/), the
# others (imu/, gnss/, odometry/) compile into this target. builtin_frontends.cpp registers
# each frontend's module with one line, so this target links every frontend target. A new
# frontend folder needs no line here. Frontends never see Ceres.
file(GLOB children RELATIVE ${CMAKE_CURRENT_SOURCE_DIR} CONFIGURE_DEPENDS
     ${CMAKE_CURRENT_SOURCE_DIR}/*)
list(SORT children)
set(sources builtin_frontends.cpp)
set(own_targets "")
foreach(child IN LISTS children)
  if(NOT IS_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/${child})
    continue()
  endif()
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${child}/CMakeLists.txt)
    list(APPEND own_targets fieldslam::frontends_${child})
  else()
    file(GLOB child_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${child}/*.cpp)
    list(APPEND sources ${child_sources})
  endif()
endforeach()
# api first: the other frontend targets link it.
add_subdirectory(api)
foreach(child IN LISTS children)
  if(NOT child STREQUAL "api" AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${child}/CMakeLists.txt)
    add_subdirectory(${child})
  endif()
endforeach()
fieldslam_add_library(frontends SOURCES ${sources})
target_link_libraries(fieldslam_frontends PUBLIC fieldslam::core ${own_targets})
