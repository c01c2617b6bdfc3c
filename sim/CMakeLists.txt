# The simulator: worlds, trajectories, sensor models and the dataset writer (core only).
fieldslam_add_library(sim SOURCES
  camera_model.cpp
  camera_run.cpp
  canal_world.cpp
  dataset.cpp
  dataset_files.cpp
  far_field_world.cpp
  faults.cpp
  field_world.cpp
  forest_world.cpp
  gnss_model.cpp
  imu_model.cpp
  lidar_model.cpp
  lidar_run.cpp
  scene.cpp
  sim_options.cpp
  sonar_run.cpp
  trajectory.cpp
  world.cpp)
target_link_libraries(fieldslam_sim PUBLIC fieldslam::core
                                    PRIVATE opencv_core opencv_imgcodecs TBB::tbb)
