# `cmake --install`: the public headers (api/, core/) under include/fieldslam/, the libraries an
# embedding program links (fieldslam::api and what it needs; static), a CMake package config
# (find_package(fieldslam CONFIG) finds the Debian dependencies again), a pkg-config file, the
# fieldslam command and the shipped configs. CPack turns the same into a .deb.
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

set(FIELDSLAM_INSTALLED_LIBRARIES core io factors frontends_api frontends_loop frontends_lidar
                                  frontends_visual frontends backends mappers api)
set(installed "")
foreach(name IN LISTS FIELDSLAM_INSTALLED_LIBRARIES)
  list(APPEND installed fieldslam_${name})
endforeach()
install(TARGETS ${installed} EXPORT fieldslamTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY ${PROJECT_SOURCE_DIR}/api ${PROJECT_SOURCE_DIR}/core
        DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/fieldslam FILES_MATCHING PATTERN "*.hpp"
        PATTERN "saved_map.hpp" EXCLUDE)
install(EXPORT fieldslamTargets NAMESPACE fieldslam::
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/fieldslam)
configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/fieldslamConfig.cmake.in
                              ${PROJECT_BINARY_DIR}/fieldslamConfig.cmake
                              INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/fieldslam)
write_basic_package_version_file(${PROJECT_BINARY_DIR}/fieldslamConfigVersion.cmake
                                 COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/fieldslamConfig.cmake
              ${PROJECT_BINARY_DIR}/fieldslamConfigVersion.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/fieldslam)

# pkg-config: the libraries in link order, then the Debian libraries they need.
set(pc_libs "")
foreach(name api mappers backends frontends frontends_lidar frontends_visual frontends_loop
             factors io core)
  string(APPEND pc_libs " -lfieldslam_${name}")
endforeach()
# Relocatable: the prefix relative to the .pc file's folder (lib/ or lib/<multiarch>/).
file(RELATIVE_PATH pc_prefix_from_pcdir "${CMAKE_INSTALL_FULL_LIBDIR}/pkgconfig"
     "${CMAKE_INSTALL_PREFIX}")
configure_file(${PROJECT_SOURCE_DIR}/cmake/fieldslam.pc.in ${PROJECT_BINARY_DIR}/fieldslam.pc
               @ONLY)
install(FILES ${PROJECT_BINARY_DIR}/fieldslam.pc DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig)

install(TARGETS fieldslam RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY ${PROJECT_SOURCE_DIR}/configs/ DESTINATION ${CMAKE_INSTALL_DATADIR}/fieldslam/configs)

# CPack: a .deb whose dependencies are the Debian packages by name (apt-get install ./x.deb).
set(CPACK_GENERATOR DEB)
set(CPACK_PACKAGE_NAME fieldslam)
set(CPACK_PACKAGE_VERSION ${PROJECT_VERSION})
set(CPACK_PACKAGE_CONTACT "fieldslam developers <fieldslam@localhost>")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY
    "factor-graph multi-sensor SLAM for field robots (library, headers, fieldslam command)")
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_SECTION science)
set(CPACK_DEBIAN_PACKAGE_DEPENDS
    "libeigen3-dev, libceres-dev, libgoogle-glog-dev, libsuitesparse-dev, libopencv-dev, libgeographiclib-dev, libyaml-cpp-dev, libtbb-dev, liblzf-dev, zlib1g-dev, libgdal-dev, libcgal-dev, nlohmann-json3-dev, libnanoflann-dev, libssl-dev")
include(CPack)
