# The frontend interface (what the estimator offers a frontend, what a frontend implements) and
# the registry of frontend modules, header-only. Every frontend target links it; it links core.
add_library(fieldslam_frontends_api INTERFACE)
add_library(fieldslam::frontends_api ALIAS fieldslam_frontends_api)
target_include_directories(fieldslam_frontends_api INTERFACE ${PROJECT_SOURCE_DIR})
target_link_libraries(fieldslam_frontends_api INTERFACE fieldslam::core)
