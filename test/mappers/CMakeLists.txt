# Tests of mappers/: the framework (host, registry, revisions, bad input) and the water layer.
file(GLOB FIELDSLAM_MAPPERS_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
# The terrain tests on ../shared/data/terrain are realdata.
set(label_terrain_realdata_test realdata)
# The plant stage on simulated sonar datasets (three seeds, about 3 s each).
set(label_plant_sonar_sim_test scenario)
foreach(src ${FIELDSLAM_MAPPERS_TESTS})
  get_filename_component(name ${src} NAME_WE)
  set(label unit)
  if(DEFINED label_${name})
    set(label ${label_${name}})
  endif()
  fieldslam_add_test(mappers_${name} SOURCES ${src} LIBS fieldslam::mappers fieldslam::io LABEL ${label})
endforeach()
# The terrain output test reads its GeoTIFFs back through GDAL (CRS, nodata).
target_link_libraries(mappers_terrain_pipeline_test PRIVATE GDAL::GDAL)
# The DSM comparison test runs eval/dsm_compare.hpp on the terrain layer's GeoTIFF writer.
target_link_libraries(mappers_terrain_dsm_eval_test PRIVATE fieldslam::eval)
# The plant scenario simulates its sonar datasets (configs/sim_field_sonar.yaml).
target_link_libraries(mappers_plant_sonar_sim_test PRIVATE fieldslam::sim)
target_compile_definitions(mappers_plant_sonar_sim_test
                           PRIVATE FIELDSLAM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
