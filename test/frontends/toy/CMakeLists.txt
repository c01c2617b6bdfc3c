# A frontend outside the built-in tree (toy_frontend.*) and the test that registers it with
# one line and runs it from a YAML config.
fieldslam_add_test(frontends_toy_test SOURCES toy_frontend.cpp toy_frontend_test.cpp
                   LIBS fieldslam::backends fieldslam::frontends fieldslam::mappers
                        fieldslam::io fieldslam::eval fieldslam::sim
                   LABEL scenario FLIGHTS)
