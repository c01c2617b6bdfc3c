# Tests of api/: the System call surface on a simulated flight (scenario).
fieldslam_add_test(api_system_test SOURCES system_test.cpp
                   LIBS fieldslam::api fieldslam::backends fieldslam::frontends fieldslam::io
                        fieldslam::eval fieldslam::sim
                   LABEL scenario FLIGHTS)
fieldslam_add_test(api_system_header_test SOURCES system_header_test.cpp LIBS fieldslam::api
                   LABEL unit)
