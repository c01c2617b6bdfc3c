# The frontend interface (what the estimator offers a frontend, what a frontend implements) and
# the registry of frontend modules, header-only. Every frontend target links it; it links core.
add_library(fieldslam_frontends_api INTERFACE)
add_library(fieldslam::frontends_api ALIAS fieldslam_frontends_api)
target_include_directories(fieldslam_frontends_api INTERFACE $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>
                                                              $<INSTALL_INTERFACE:include/fieldslam>)
set_target_properties(fieldslam_frontends_api PROPERTIES EXPORT_NAME frontends_api)
target_link_libraries(fieldslam_frontends_api INTERFACE fieldslam::core)
