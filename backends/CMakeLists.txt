# The backend: sliding window with Schur marginalization, the estimator that wires the
# frontends to it, the final batch.
fieldslam_add_library(backends SOURCES
  constraint_makers.cpp
  estimator.cpp
  estimator_finish.cpp
  estimator_global.cpp
  estimator_map.cpp
  factor_builder.cpp
  global_graph.cpp
  graph_state.cpp
  keyframe_data_router.cpp
  module_timing.cpp
  pose_graph.cpp
  sliding_window.cpp
  sliding_window_covariance.cpp
  variance_components.cpp)
target_link_libraries(fieldslam_backends PUBLIC fieldslam::core fieldslam::factors
                                                fieldslam::frontends_api Ceres::ceres)
