# evo's command-line option language (CLI11), shared by `fieldslam eval` and the test that
# replays evo's command lines: a target of its own so that eval itself parses no command lines.
fieldslam_add_library(eval_cli SOURCES evo_cli.cpp estimate_labels.cpp)
target_link_libraries(fieldslam_eval_cli PUBLIC fieldslam::core fieldslam::io fieldslam::eval
                                                CLI11::CLI11)
