# Visual frontend: rectification, ORB with grid bucketing, stereo matching, tracking against a
# local landmark map with PnP-RANSAC and a stereo refinement; loop closure by place recognition
# (frontends/loop's bag of words and consistency guard).
fieldslam_add_library(frontends_visual SOURCES
  keyframe_features.cpp
  landmark_map.cpp
  orb_extractor.cpp
  pose_refiner.cpp
  stereo_matcher.cpp
  stereo_odometry.cpp
  stereo_rectifier.cpp
  visual_frontend.cpp
  visual_frontend_map.cpp
  visual_map_localizer.cpp
  visual_loop_closure.cpp
  visual_module.cpp
  visual_options.cpp)
target_link_libraries(fieldslam_frontends_visual
  PUBLIC fieldslam::core fieldslam::frontends_api fieldslam::frontends_loop Eigen3::Eigen
         opencv_core opencv_features2d
  PRIVATE opencv_imgproc opencv_calib3d)
