fieldslam_add_test(frontends_visual_test
  SOURCES
    keyframe_features_test.cpp
    real_data_test.cpp
    stereo_matcher_test.cpp
    stereo_odometry_test.cpp
    stereo_rectifier_test.cpp
    visual_frontend_test.cpp
    visual_test_support.cpp
  LIBS fieldslam::frontends_visual fieldslam::io fieldslam::eval fieldslam::sim
  LABEL unit
  GROUPS realdata "RealData.*:Kitti06.*:StereoMatcher.AgreesWithSemiGlobalMatchingOnAKittiPair:StereoRectifier.EurocPairsShareRowsAfterRectification:StereoRectifier.KittiPassesThrough:VisualFrontend.KeyframeConstraintsOnKitti06")

# The frontend on a simulated canal flight (from the flight cache).
fieldslam_add_test(frontends_visual_sim_test
  SOURCES simulated_data_test.cpp visual_test_support.cpp
  LIBS fieldslam::frontends_visual fieldslam::io fieldslam::eval fieldslam::sim
  LABEL scenario FLIGHTS)

# Loop closure by place recognition through the estimator: KITTI 06 driven there and back
# (realdata), a simulated canal flight out and back (scenario).
fieldslam_add_test(frontends_visual_loop_test
  SOURCES visual_loop_test.cpp visual_test_support.cpp
  LIBS fieldslam::backends fieldslam::frontends fieldslam::io fieldslam::eval fieldslam::sim
  LABEL scenario FLIGHTS
  GROUPS realdata "VisualLoop.Kitti*")

# The frontend on simulated far-field runs at KITTI's camera geometry (from the flight cache).
fieldslam_add_test(frontends_visual_far_field_test
  SOURCES far_field_test.cpp visual_test_support.cpp
  LIBS fieldslam::frontends_visual fieldslam::io fieldslam::eval fieldslam::sim
  LABEL scenario FLIGHTS)
