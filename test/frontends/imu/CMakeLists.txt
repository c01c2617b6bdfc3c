# Tests of frontends/imu/ (simulated and real IMU data).
file(GLOB FIELDSLAM_FRONTENDS_IMU_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
foreach(src ${FIELDSLAM_FRONTENDS_IMU_TESTS})
  get_filename_component(name ${src} NAME_WE)
  set(label unit)
  if(name STREQUAL "euroc_preintegration_test")
    set(label realdata)  # the EuRoC excerpt in ../shared/data
  endif()
  fieldslam_add_test(frontends_imu_${name} SOURCES ${src} LIBS fieldslam::frontends LABEL ${label})
endforeach()
