find_package(GTest REQUIRED)
include(GoogleTest)

# Shared real data lives beside the checkout (../shared/data); tests skip what is absent
# unless CI=true, where absence is a failure (test/support/data.hpp).
get_filename_component(FIELDSLAM_SHARED_DATA_DIR "${PROJECT_SOURCE_DIR}/../shared/data" ABSOLUTE)

# Simulated flights are generated once per test run into this cache (test/support/
# flight_cache.hpp); every test that reads it requires the flight_cache fixture, whose setup
# empties it at the start of each ctest run (no flight from an older simulator is reused) and
# whose cleanup empties it at the end (unless FIELDSLAM_KEEP_TEST_DATA is set).
set(FIELDSLAM_FLIGHT_CACHE_DIR ${PROJECT_BINARY_DIR}/test/flight_cache)

add_subdirectory(support)

# Every test carries exactly one label, so a group runs alone (`ctest -L unit`):
#   unit      fast checks on synthetic input (the inner loop; `ctest -L unit` in under a minute);
#   scenario  simulated flights and long estimator runs;
#   realdata  tests reading ../shared/data (they skip when it is absent).
set(FIELDSLAM_TEST_LABELS unit scenario realdata)

function(_fieldslam_check_label where label)
  if(NOT label IN_LIST FIELDSLAM_TEST_LABELS)
    message(FATAL_ERROR "${where}: label '${label}' is not one of: ${FIELDSLAM_TEST_LABELS}")
  endif()
endfunction()

# fieldslam_add_test(name SOURCES a.cpp b.cpp LIBS fieldslam::io ...
#                    LABEL unit|scenario|realdata [GROUPS label filter [label filter ...]]
#                    [FLIGHTS] [TIMEOUT s])
# LABEL is required; it labels every test of the executable, but for those GROUPS claims: each
# pair discovers the executable again with a gtest filter ("Suite.*:Other.Test") under its own
# label. The filters are made disjoint (a test goes to the first group it matches) and LABEL
# gets the rest, so each test is registered once with exactly one label. FLIGHTS: the tests
# read simulated flights from the flight cache (links it, requires the flight_cache fixture);
# the executable's FlightCache.* tests (which only generate its flights) become the setup of a
# fixture <name>_flights that its other tests require, so ctest runs them first and no test
# holds one of ctest's slots waiting for a flight another process is generating.
# Every test's TIMEOUT is multiplied by FIELDSLAM_TEST_TIMEOUT_SCALE (scripts/sanitize.sh sets it:
# under the sanitizers the suite runs several times slower, and ctest's --timeout does not
# override a TIMEOUT property). fieldslam_add_test scales its own; a folder that sets TIMEOUT on
# plain add_test tests calls fieldslam_scale_test_timeouts() at its end.
set(FIELDSLAM_TEST_TIMEOUT_SCALE 1 CACHE STRING "Factor on every test's TIMEOUT (sanitizers: 15)")
function(fieldslam_scale_test_timeouts)
  if(FIELDSLAM_TEST_TIMEOUT_SCALE EQUAL 1)
    return()
  endif()
  get_property(tests DIRECTORY PROPERTY TESTS)
  foreach(t ${tests})
    get_test_property(${t} TIMEOUT seconds)
    if(seconds)
      math(EXPR seconds "${seconds} * ${FIELDSLAM_TEST_TIMEOUT_SCALE}")
      set_tests_properties(${t} PROPERTIES TIMEOUT ${seconds})
    endif()
  endforeach()
endfunction()

function(fieldslam_add_test name)
  cmake_parse_arguments(ARG "FLIGHTS" "TIMEOUT;LABEL" "SOURCES;LIBS;GROUPS" ${ARGN})
  if(NOT ARG_LABEL)
    message(FATAL_ERROR "fieldslam_add_test(${name}): LABEL unit|scenario|realdata is required")
  endif()
  _fieldslam_check_label("fieldslam_add_test(${name})" ${ARG_LABEL})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE fieldslam_test_support ${ARG_LIBS} GTest::gtest_main)
  fieldslam_set_warnings(${name})
  if(NOT ARG_TIMEOUT)
    set(ARG_TIMEOUT 300)
  endif()
  math(EXPR ARG_TIMEOUT "${ARG_TIMEOUT} * ${FIELDSLAM_TEST_TIMEOUT_SCALE}")
  set(extra "")
  set(claimed "")
  if(ARG_FLIGHTS)
    target_link_libraries(${name} PRIVATE fieldslam_test_flights)
    # One fixture name only (gtest_discover_tests cannot pass a list as a property): the cache's
    # reset and cleanup are the setup and cleanup of every <name>_flights too (end of file).
    set(extra FIXTURES_REQUIRED ${name}_flights)
    set_property(GLOBAL APPEND PROPERTY FIELDSLAM_FLIGHT_FIXTURES ${name}_flights)
    gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 TEST_PREFIX "${name}."
                         TEST_FILTER "FlightCache.*"
                         PROPERTIES TIMEOUT ${ARG_TIMEOUT} LABELS scenario
                                    FIXTURES_SETUP ${name}_flights FIXTURES_REQUIRED flight_cache
                         WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
    set(claimed "FlightCache.*")
  endif()
  list(LENGTH ARG_GROUPS n)
  math(EXPR odd "${n} % 2")
  if(odd)
    message(FATAL_ERROR "fieldslam_add_test(${name}): GROUPS takes label filter pairs")
  endif()
  while(ARG_GROUPS)
    list(POP_FRONT ARG_GROUPS label filter)
    _fieldslam_check_label("fieldslam_add_test(${name}) GROUPS" ${label})
    if(claimed)
      set(group_filter "${filter}-${claimed}")
      set(claimed "${claimed}:${filter}")
    else()
      set(group_filter "${filter}")
      set(claimed "${filter}")
    endif()
    gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 TEST_PREFIX "${name}."
                         TEST_FILTER "${group_filter}"
                         PROPERTIES TIMEOUT ${ARG_TIMEOUT} LABELS ${label} ${extra}
                         WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
  endwhile()
  if(claimed)
    set(rest TEST_FILTER "-${claimed}")
  else()
    set(rest "")
  endif()
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 TEST_PREFIX "${name}." ${rest}
                       PROPERTIES TIMEOUT ${ARG_TIMEOUT} LABELS ${ARG_LABEL} ${extra}
                       WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
endfunction()

# The flight cache's fixture (see above).
add_test(NAME flight_cache.reset
         COMMAND ${CMAKE_COMMAND} -DDIR=${FIELDSLAM_FLIGHT_CACHE_DIR} -DKEEP_IF_ASKED=OFF
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/empty_flight_cache.cmake)
set_tests_properties(flight_cache.reset PROPERTIES FIXTURES_SETUP flight_cache LABELS scenario)
add_test(NAME flight_cache.cleanup
         COMMAND ${CMAKE_COMMAND} -DDIR=${FIELDSLAM_FLIGHT_CACHE_DIR} -DKEEP_IF_ASKED=ON
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/empty_flight_cache.cmake)
set_tests_properties(flight_cache.cleanup PROPERTIES FIXTURES_CLEANUP flight_cache LABELS scenario)

# No test without exactly one of the labels (gtest's discovered ones included): fails naming them.
add_test(NAME meta.every_test_has_exactly_one_label
         COMMAND ${CMAKE_COMMAND} -DCTEST=${CMAKE_CTEST_COMMAND} -DBUILD=${PROJECT_BINARY_DIR}
                 "-DLABELS=${FIELDSLAM_TEST_LABELS}"
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/check_test_labels.cmake)
set_tests_properties(meta.every_test_has_exactly_one_label PROPERTIES LABELS unit TIMEOUT 60)

add_subdirectory(core)
add_subdirectory(io)
add_subdirectory(eval)
add_subdirectory(factors)
add_subdirectory(backends)
add_subdirectory(mappers)
add_subdirectory(frontends)
add_subdirectory(api)
add_subdirectory(install)
add_subdirectory(apps)
add_subdirectory(sim)
add_subdirectory(house)

# Every <name>_flights fixture (fieldslam_add_test FLIGHTS) starts with the emptied cache and
# ends before it is emptied again.
get_property(flight_fixtures GLOBAL PROPERTY FIELDSLAM_FLIGHT_FIXTURES)
set_tests_properties(flight_cache.reset PROPERTIES
                     FIXTURES_SETUP "flight_cache;${flight_fixtures}")
set_tests_properties(flight_cache.cleanup PROPERTIES
                     FIXTURES_CLEANUP "flight_cache;${flight_fixtures}")

fieldslam_scale_test_timeouts()
