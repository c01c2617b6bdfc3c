file(GLOB FIELDSLAM_EVAL_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
foreach(src ${FIELDSLAM_EVAL_TESTS})
  get_filename_component(name ${src} NAME_WE)
  # evo_reference_test reads evo's results in ../shared/data; kitti_drift_test the devkit's.
  set(label unit)
  set(groups "")
  if(name STREQUAL "evo_reference_test")
    set(label realdata)
  elseif(name STREQUAL "kitti_drift_test")
    set(groups realdata "KittiDrift.MatchesDevkitDefinitionOnExampleResults")
  endif()
  fieldslam_add_test(eval_${name} SOURCES ${src} LIBS fieldslam::eval fieldslam::eval_cli fieldslam::io
                     LABEL ${label} GROUPS ${groups})
endforeach()
# The ground score test simulates a short crop-field scan for its labeled returns.
target_link_libraries(eval_ground_metrics_test PRIVATE fieldslam::sim)
