# Tests of factors/: every factor and manifold goes through test/support's Jacobian and
# manifold-axiom checks.
file(GLOB FIELDSLAM_FACTORS_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
foreach(src ${FIELDSLAM_FACTORS_TESTS})
  get_filename_component(name ${src} NAME_WE)
  fieldslam_add_test(factors_${name} SOURCES ${src} LIBS fieldslam::factors fieldslam::frontends
                     LABEL unit)
endforeach()
