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
