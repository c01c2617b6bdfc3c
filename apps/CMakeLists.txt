# The fieldslam command: the only place that parses command lines, prints and exits.
add_subdirectory(eval_cli)
add_executable(fieldslam
  main.cpp
  console.cpp
  component_names.cpp
  config_command.cpp
  dataset_command.cpp
  demo_command.cpp
  eval_command.cpp
  glog_route.cpp
  interrupt.cpp
  map_command.cpp
  output_folder.cpp
  run_command.cpp
  run_job.cpp
  run_layers.cpp
  run_outputs.cpp
  simulate_command.cpp
  sweep_command.cpp
  sweep_html.cpp
  sweep_plan.cpp
  sweep_provenance.cpp
  sweep_results.cpp
  sweep_runs.cpp
  sweep_tables.cpp
  terrain_command.cpp
  vegetation_command.cpp)
# The version and git commit the runs and sweeps record (apps/build_info.hpp, at every build).
add_custom_target(fieldslam_build_info
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DVERSION=${PROJECT_VERSION}
          -DOUT=${CMAKE_CURRENT_BINARY_DIR}/generated/apps/build_info.hpp
          -P ${PROJECT_SOURCE_DIR}/cmake/BuildInfo.cmake
  BYPRODUCTS ${CMAKE_CURRENT_BINARY_DIR}/generated/apps/build_info.hpp)
add_dependencies(fieldslam fieldslam_build_info)
target_include_directories(fieldslam PRIVATE ${PROJECT_SOURCE_DIR}
                                             ${CMAKE_CURRENT_BINARY_DIR}/generated)
target_link_libraries(fieldslam PRIVATE fieldslam::core fieldslam::io fieldslam::eval fieldslam::eval_cli
                                        fieldslam::factors fieldslam::frontends
                                        fieldslam::backends fieldslam::mappers fieldslam::api
                                        fieldslam::sim
                                        CLI11::CLI11 nlohmann_json::nlohmann_json
                                        OpenSSL::Crypto Threads::Threads glog::glog)
fieldslam_set_warnings(fieldslam)

# Example of embedding the library in another program (README, "Embedding").
add_executable(fieldslam_embed_example examples/embed_reader.cpp)
target_link_libraries(fieldslam_embed_example PRIVATE fieldslam::core fieldslam::io)
fieldslam_set_warnings(fieldslam_embed_example)
# The System example, built in the tree too (test/install builds it against an install prefix).
add_executable(fieldslam_embed_system examples/embed_system.cpp)
target_link_libraries(fieldslam_embed_system PRIVATE fieldslam::api)
fieldslam_set_warnings(fieldslam_embed_system)
