# cmake -DDIR=<cache> -DKEEP_IF_ASKED=ON|OFF -P empty_flight_cache.cmake: empties the flight
# cache (test/support/flight_cache.hpp); with KEEP_IF_ASKED it keeps it when
# FIELDSLAM_KEEP_TEST_DATA is set in the environment (the end of a run, for inspection).
if(KEEP_IF_ASKED AND DEFINED ENV{FIELDSLAM_KEEP_TEST_DATA})
  message(STATUS "flight cache kept: ${DIR}")
  return()
endif()
file(REMOVE_RECURSE "${DIR}")
