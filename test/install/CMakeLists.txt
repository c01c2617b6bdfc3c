# The installed package: the embedding example configured, built and run against an install
# prefix (scenario: it installs, configures and builds a project of its own).
add_test(NAME install.EmbeddingExampleBuildsAndRunsAgainstTheInstalledPackage
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/install_test.sh ${PROJECT_BINARY_DIR}
                 ${PROJECT_SOURCE_DIR})
set_tests_properties(install.EmbeddingExampleBuildsAndRunsAgainstTheInstalledPackage
                     PROPERTIES TIMEOUT 600 LABELS scenario)

fieldslam_scale_test_timeouts()
