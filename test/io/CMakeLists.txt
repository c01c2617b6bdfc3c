file(GLOB FIELDSLAM_IO_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
# The tests reading ../shared/data (label realdata; the rest of each file is unit).
set(realdata_dataset_test
    "Dataset.DetectsFormatsAndRejectsOtherFolders:Dataset.GroundTruthOverrideIsSniffed")
set(realdata_euroc_source_test
    "EurocSource.V101ExcerptCountsAndStamps:EurocSource.V101ExcerptCalibration:EurocSource.UnpairedAndUnreadableFramesAreSkipped")
set(realdata_kitti_bin_io_test "KittiBinIo.RealScansMatchTheRawFloats")
set(realdata_kitti_source_test
    "KittiSource.Sequence06StereoWithIndexTime:KittiSource.LidarBeforeStereoAtEqualStampsAndCorruptImagesSkipped")
set(realdata_pcd_io_test "PcdIo.OusterFramesHaveHeaderCountsAndSweepTimes")
set(realdata_ply_io_test "PlyIo.RegistrationScanPair:PlyIo.TerrainSampleWithDoubleCoordinates")
set(realdata_rosbag_io_test "RosbagIo.EvoExampleBag")
set(realdata_scan_folder_source_test "ScanFolder.SharedScanFoldersAreDetected")
set(realdata_trajectory_io_test "TrajectoryIo.ReadsEvoTestData")
set(realdata_xyz_text_io_test "XyzTextIo.LibpointmatcherCarClouds")
foreach(src ${FIELDSLAM_IO_TESTS})
  get_filename_component(name ${src} NAME_WE)
  set(groups "")
  if(DEFINED realdata_${name})
    set(groups GROUPS realdata "${realdata_${name}}")
  endif()
  fieldslam_add_test(io_${name} SOURCES ${src} LIBS fieldslam::io LABEL unit ${groups})
endforeach()
# The raster test reads its GeoTIFFs and PNGs back through GDAL and OpenCV itself.
target_link_libraries(io_raster_io_test PRIVATE GDAL::GDAL opencv_core opencv_imgcodecs)
# The label/colour image test writes its PNGs with OpenCV itself.
target_link_libraries(io_semantic_image_io_test PRIVATE opencv_core opencv_imgcodecs)
