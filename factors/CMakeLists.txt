# Ceres cost functions and manifolds. Parameter layout: factors/parameter_layout.hpp.
fieldslam_add_library(factors SOURCES
  imu_factor.cpp
  marginalization_prior.cpp
  pose_manifold.cpp
  stereo_reprojection_factor.cpp)
target_link_libraries(fieldslam_factors PUBLIC fieldslam::core Ceres::ceres)
