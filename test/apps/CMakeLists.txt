# End-to-end checks of the fieldslam command: exit codes, messages, documentation.
set(EXPECT ${CMAKE_CURRENT_SOURCE_DIR}/expect.sh)
set(FIXTURES ${CMAKE_CURRENT_SOURCE_DIR}/fixtures)

# fieldslam_cli_test(name code regex command...): labelled unit; the ones reading
# ../shared/data are relabelled realdata below (fieldslam_realdata_cli_test).
function(fieldslam_cli_test name code regex)
  add_test(NAME apps.${name} COMMAND ${EXPECT} ${code} ${regex} ${ARGN})
  set_tests_properties(apps.${name} PROPERTIES TIMEOUT 300 LABELS unit)
endfunction()
function(fieldslam_realdata_cli_test name)
  fieldslam_cli_test(${name} ${ARGN})
  set_tests_properties(apps.${name} PROPERTIES LABELS realdata)
endfunction()

fieldslam_cli_test(help 0 "Subcommands:" $<TARGET_FILE:fieldslam> --help)
fieldslam_cli_test(no_subcommand 2 "subcommand is required" $<TARGET_FILE:fieldslam>)
fieldslam_cli_test(config_defaults 0 "dataset.kitti.scan_rate_hz +double +10.0"
                   $<TARGET_FILE:fieldslam> config --defaults)
fieldslam_cli_test(config_typo 3 "typo.yaml:4:5: 'dataset.kitti.scan_rate'.*did you mean 'scan_rate_hz'"
                   $<TARGET_FILE:fieldslam> config --check ${FIXTURES}/typo.yaml)
fieldslam_cli_test(config_range 3 "out_of_range.yaml:3:.*out of range"
                   $<TARGET_FILE:fieldslam> config --check ${FIXTURES}/out_of_range.yaml)
fieldslam_cli_test(config_set_typo 3 "--set dataset.kiti.sequence.*did you mean 'kitti'"
                   $<TARGET_FILE:fieldslam> config --check ${PROJECT_SOURCE_DIR}/configs/kitti.yaml
                   --set dataset.kiti.sequence=06)
# A bad --set value names the --set argument; names the registries refuse are refused by
# config --check as by run, at the list item's file:line.
fieldslam_cli_test(config_set_bad_value 3 "error: --set backend.window_size=abc: 'backend.window_size': expected an integer"
                   $<TARGET_FILE:fieldslam> config --check ${PROJECT_SOURCE_DIR}/configs/sim_imu_gnss.yaml
                   --set backend.window_size=abc)
fieldslam_cli_test(config_unknown_frontend 3 "unknown_frontend.yaml:5:7: 'estimator.frontends': unknown frontend 'vsual' \\(known: gnss, imu, lidar, odometry, visual\\)"
                   $<TARGET_FILE:fieldslam> config --check ${FIXTURES}/unknown_frontend.yaml)
fieldslam_cli_test(run_unknown_frontend_line 3 "unknown_frontend.yaml:5:7: 'estimator.frontends': unknown frontend 'vsual'"
                   $<TARGET_FILE:fieldslam> run --config ${FIXTURES}/unknown_frontend.yaml
                   --dataset /nonexistent/sim_flight --out ${CMAKE_CURRENT_BINARY_DIR}/run_missing)
fieldslam_cli_test(config_repeated_mapper 3 "repeated_mapper.yaml:4:31: 'mapping.mappers': 'point_map' is listed twice"
                   $<TARGET_FILE:fieldslam> config --check ${FIXTURES}/repeated_mapper.yaml)
fieldslam_cli_test(config_unknown_frontend_set 3 "--set estimator.frontends=\\[imu,foo\\]: 'estimator.frontends': unknown frontend 'foo'"
                   $<TARGET_FILE:fieldslam> config --check ${PROJECT_SOURCE_DIR}/configs/sim_imu_gnss.yaml
                   --set estimator.frontends=[imu,foo])
# run --help names every exit code and every registered frontend and mapper.
add_test(NAME apps.run_help_complete
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/run_help.sh $<TARGET_FILE:fieldslam> ${PROJECT_SOURCE_DIR})
set_tests_properties(apps.run_help_complete PROPERTIES LABELS unit)
# -q prints no progress; a failed run's error is the last line of its run.log.
add_test(NAME apps.quiet_and_run_log
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/quiet_and_run_log.sh $<TARGET_FILE:fieldslam>
                 ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/quiet_and_run_log)
set_tests_properties(apps.quiet_and_run_log PROPERTIES TIMEOUT 300 LABELS scenario)
fieldslam_cli_test(config_conflict 2 "exclude each other"
                   $<TARGET_FILE:fieldslam> config --defaults --check ${FIXTURES}/typo.yaml)
fieldslam_cli_test(config_missing_file 2 "File does not exist"
                   $<TARGET_FILE:fieldslam> config --check /nonexistent.yaml)
# Every shipped config must load strictly (no unknown keys, values in range).
file(GLOB SHIPPED_CONFIGS CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/configs/*.yaml)
foreach(cfg ${SHIPPED_CONFIGS})
  get_filename_component(stem ${cfg} NAME_WE)
  fieldslam_cli_test(config_shipped_${stem} 0 "fieldslam configuration" $<TARGET_FILE:fieldslam> config --check ${cfg})
endforeach()

add_test(NAME apps.config_reference_is_current
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/config_reference_current.sh $<TARGET_FILE:fieldslam>
                 ${PROJECT_SOURCE_DIR}/docs/CONFIG.md)
set_tests_properties(apps.config_reference_is_current PROPERTIES LABELS unit)

# dataset info on the shared real data (the io tests fail under CI when it is missing).
if(EXISTS ${FIELDSLAM_SHARED_DATA_DIR}/kitti06_stereo)
  fieldslam_realdata_cli_test(dataset_info_kitti 0 "stereo: 51 from 0 to 5000000000 ns"
                     $<TARGET_FILE:fieldslam> dataset info
                     --dataset ${FIELDSLAM_SHARED_DATA_DIR}/kitti06_stereo
                     --config ${PROJECT_SOURCE_DIR}/configs/kitti.yaml)
endif()
if(EXISTS ${FIELDSLAM_SHARED_DATA_DIR}/euroc_v101_excerpt)
  fieldslam_realdata_cli_test(dataset_info_euroc_window 0 "imu: "
                     $<TARGET_FILE:fieldslam> dataset info
                     --dataset ${FIELDSLAM_SHARED_DATA_DIR}/euroc_v101_excerpt
                     --config ${PROJECT_SOURCE_DIR}/configs/euroc.yaml --set dataset.duration_s=1
                     --out ${CMAKE_CURRENT_BINARY_DIR}/dataset_info_euroc)
endif()
fieldslam_cli_test(dataset_missing 5 "does not exist"
                   $<TARGET_FILE:fieldslam> dataset info --dataset /nonexistent/dataset)
fieldslam_cli_test(embed_example_usage 2 "usage:" $<TARGET_FILE:fieldslam_embed_example>)

# The Quick start's main job: `fieldslam demo` end to end (the estimator on the embedded
# simulated flight; demo_test.cpp reads what it writes), and a bad --set failing before the
# simulation starts.
fieldslam_add_test(apps_demo SOURCES demo_test.cpp
                   LIBS fieldslam::io fieldslam::eval fieldslam::sim nlohmann_json::nlohmann_json
                   LABEL scenario)
target_compile_definitions(apps_demo PRIVATE FIELDSLAM_BIN="$<TARGET_FILE:fieldslam>")
add_dependencies(apps_demo fieldslam)
fieldslam_cli_test(demo_bad_set 3 "sim.duraton_s.*did you mean 'duration_s'"
                   $<TARGET_FILE:fieldslam> demo --out ${CMAKE_CURRENT_BINARY_DIR}/demo_bad_set
                   --set sim.duraton_s=60)

# fieldslam eval: the seed metrics on small fixtures (scores worked out in est_sections.csv)
# and evo's former rpe-for-each on evo's example bag (its stored means, to 6 decimals).
set(EVAL_FIXTURES ${FIXTURES}/eval)
fieldslam_cli_test(eval_segscore 0 "score \\(width\\): 96\\.500 %  \\(N = 4"
                   $<TARGET_FILE:fieldslam> eval segscore ${EVAL_FIXTURES}/gt_sections.csv
                   ${EVAL_FIXTURES}/est_sections.csv
                   --save_results ${CMAKE_CURRENT_BINARY_DIR}/segscore.json)
fieldslam_cli_test(eval_segscore_column 0 "score \\(height\\): 93\\.750 %"
                   $<TARGET_FILE:fieldslam> eval segscore ${EVAL_FIXTURES}/gt_sections.csv
                   ${EVAL_FIXTURES}/est_sections.csv --column height)
fieldslam_cli_test(eval_segscore_lengths 4 "est_short.csv: has 3 rows but the ground truth .*has 4"
                   $<TARGET_FILE:fieldslam> eval segscore ${EVAL_FIXTURES}/gt_sections.csv
                   ${EVAL_FIXTURES}/est_short.csv)
fieldslam_cli_test(eval_segscore_zero_gt 4 "gt_zero.csv:3:2: 'width': ground truth must be > 0"
                   $<TARGET_FILE:fieldslam> eval segscore ${EVAL_FIXTURES}/gt_zero.csv
                   ${EVAL_FIXTURES}/est_sections.csv)
fieldslam_cli_test(eval_segscore_nan 4 "est_nan.csv:4:2: 'width': expected a finite number, found 'nan'"
                   $<TARGET_FILE:fieldslam> eval segscore ${EVAL_FIXTURES}/gt_sections.csv
                   ${EVAL_FIXTURES}/est_nan.csv)
fieldslam_cli_test(eval_segscore_unknown_column 4 "no column 'widht' \\(did you mean 'width'\\?\\)"
                   $<TARGET_FILE:fieldslam> eval segscore ${EVAL_FIXTURES}/gt_sections.csv
                   ${EVAL_FIXTURES}/est_sections.csv --column widht)
fieldslam_cli_test(eval_dsm 0 "top: rmse 0\\.2500 m, bias \\+0\\.2500 m, pearson 1 \\(9 samples\\)"
                   $<TARGET_FILE:fieldslam> eval dsm ${EVAL_FIXTURES}/dsm_a.asc
                   ${EVAL_FIXTURES}/dsm_b.asc --profile top:0.5,3.5,4.5,3.5
                   --profile bottom:0.5,0.5,4.5,0.5
                   --save_results ${CMAKE_CURRENT_BINARY_DIR}/dsm.json)
fieldslam_cli_test(eval_dsm_constant 0 "bottom: rmse 0\\.0000 m.*pearson n/a \\(a profile is constant\\)"
                   $<TARGET_FILE:fieldslam> eval dsm ${EVAL_FIXTURES}/dsm_a.asc
                   ${EVAL_FIXTURES}/dsm_b.asc --profile bottom:0.5,0.5,4.5,0.5)
fieldslam_cli_test(eval_dsm_no_overlap 4 "fewer than 2 samples where both rasters have data"
                   $<TARGET_FILE:fieldslam> eval dsm ${EVAL_FIXTURES}/dsm_a.asc
                   ${EVAL_FIXTURES}/dsm_b.asc --profile 10,10,20,20)
fieldslam_cli_test(eval_dsm_truncated 4 "dsm_truncated.asc:8: found 14 values, expected nrows x ncols = 20"
                   $<TARGET_FILE:fieldslam> eval dsm ${EVAL_FIXTURES}/dsm_a.asc
                   ${EVAL_FIXTURES}/dsm_truncated.asc --profile 0.5,3.5,4.5,3.5)
fieldslam_cli_test(eval_dsm_bad_profile 2 "expected x0,y0,x1,y1"
                   $<TARGET_FILE:fieldslam> eval dsm ${EVAL_FIXTURES}/dsm_a.asc
                   ${EVAL_FIXTURES}/dsm_b.asc --profile 0.5,3.5,4.5)
if(EXISTS ${FIELDSLAM_SHARED_DATA_DIR}/evo_test/ROS_example.bag)
  fieldslam_realdata_cli_test(eval_rpe_for_each_bag 0 "10\\.0\\(m\\).1\\.162996.\\(2436 pairs\\)"
                     $<TARGET_FILE:fieldslam> eval rpe-for-each bag
                     ${FIELDSLAM_SHARED_DATA_DIR}/evo_test/ROS_example.bag groundtruth ORB-SLAM
                     -b 10 20 30 40 50 -t 0.1 0.1 0.1 0.1 0.1)
  fieldslam_realdata_cli_test(eval_rpe_for_each_bag_sptam 0 "50\\.0\\(m\\).4\\.535536"
                     $<TARGET_FILE:fieldslam> eval rpe-for-each bag
                     ${FIELDSLAM_SHARED_DATA_DIR}/evo_test/ROS_example.bag groundtruth S-PTAM
                     -b 10 50 -t 0.1 0.1 --save_results ${CMAKE_CURRENT_BINARY_DIR}/for_each.json)
  fieldslam_realdata_cli_test(eval_rpe_for_each_topic 4 "no topic 'odom' in the bag. its topics: groundtruth"
                     $<TARGET_FILE:fieldslam> eval rpe-for-each bag
                     ${FIELDSLAM_SHARED_DATA_DIR}/evo_test/ROS_example.bag groundtruth odom
                     -b 10 -t 0.1)
endif()
# eval report with an estimate that cannot be evaluated (no stamps in common; a short KITTI
# result): marked with the reason, the others reported with evo's figures, exit code 4; labels.
if(EXISTS ${FIELDSLAM_SHARED_DATA_DIR}/evo_test/KITTI_00_ORB.txt)
  add_test(NAME apps.eval_report_marks_unevaluated
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/eval_report_unevaluated.sh $<TARGET_FILE:fieldslam>
                   ${FIELDSLAM_SHARED_DATA_DIR}/evo_test ${CMAKE_CURRENT_BINARY_DIR}/eval_report_unevaluated)
  set_tests_properties(apps.eval_report_marks_unevaluated PROPERTIES TIMEOUT 300 LABELS realdata)
endif()
fieldslam_cli_test(eval_rpe_for_each_counts 2 "as many of one as of the other"
                   $<TARGET_FILE:fieldslam> eval rpe-for-each tum ref.tum est.tum -b 10 20 -t 0.1)

# fieldslam run end to end: a 40 s simulated canal flight (IMU + GNSS) through
# configs/sim_imu_gnss.yaml; every output file, an APE line.
add_test(NAME apps.run_sim_imu_gnss
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/run_sim.sh $<TARGET_FILE:fieldslam>
                 ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/run_sim)
set_tests_properties(apps.run_sim_imu_gnss PROPERTIES TIMEOUT 600 LABELS scenario)
# Interrupted work never looks finished: Ctrl-C in simulate and run, manifests, refusals.
add_test(NAME apps.interrupted_work_is_marked_and_refused
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/interrupted_work.sh $<TARGET_FILE:fieldslam>
                 ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/interrupted_work)
set_tests_properties(apps.interrupted_work_is_marked_and_refused PROPERTIES TIMEOUT 300
                     LABELS scenario)
# Bad input to fieldslam run: a missing dataset or config names the path; an unknown frontend
# is a config error naming the known ones (checked before the dataset is opened).
fieldslam_cli_test(run_missing_dataset 5 "/nonexistent/sim_flight"
                   $<TARGET_FILE:fieldslam> run --config ${PROJECT_SOURCE_DIR}/configs/sim_imu_gnss.yaml
                   --dataset /nonexistent/sim_flight --out ${CMAKE_CURRENT_BINARY_DIR}/run_missing)
fieldslam_cli_test(run_missing_config 5 "/nonexistent/run.yaml"
                   $<TARGET_FILE:fieldslam> run --config /nonexistent/run.yaml
                   --dataset /nonexistent/sim_flight --out ${CMAKE_CURRENT_BINARY_DIR}/run_missing)
fieldslam_cli_test(run_unknown_frontend 3 "estimator.frontends.*unknown frontend 'foo' \\(known: .*gnss.*imu"
                   $<TARGET_FILE:fieldslam> run --config ${PROJECT_SOURCE_DIR}/configs/sim_imu_gnss.yaml
                   --set estimator.frontends=[foo]
                   --dataset /nonexistent/sim_flight --out ${CMAKE_CURRENT_BINARY_DIR}/run_missing)
# An unknown mapper is a config error naming the known ones, before the dataset is opened.
fieldslam_cli_test(run_unknown_mapper 3 "mapping.mappers.*unknown mapper 'lakes' \\(known: point_map, semantic, terrain, vegetation, water\\)"
                   $<TARGET_FILE:fieldslam> run --config ${PROJECT_SOURCE_DIR}/configs/canal_water.yaml
                   --set mapping.mappers=[point_map,lakes]
                   --dataset /nonexistent/sim_flight --out ${CMAKE_CURRENT_BINARY_DIR}/run_missing)
# A background loop closure delivered at or beyond the window's size would reach only the
# final batch: a config error naming the key (checked when the frontends are built).
if(EXISTS ${FIELDSLAM_SHARED_DATA_DIR}/kitti_scans)
  fieldslam_realdata_cli_test(run_loop_delivery_beyond_window 3
                     "deliver_after_keyframes.*3 keyframes must be below backend.window_size \\(3\\)"
                     $<TARGET_FILE:fieldslam> run --config ${PROJECT_SOURCE_DIR}/configs/lidar_only.yaml
                     --dataset ${FIELDSLAM_SHARED_DATA_DIR}/kitti_scans
                     --set lidar_frontend.loop_closure.enabled=true --set backend.window_size=3
                     --out ${CMAKE_CURRENT_BINARY_DIR}/run_loop_delivery)
endif()
# Localization-only mode through `fieldslam run`: a map of the KITTI scans (and of KITTI 06's
# stereo frames), then the same data localized on it; a localize run without a map is a config error naming the key, one with a
# map file that is not there names the file.
if(EXISTS ${FIELDSLAM_SHARED_DATA_DIR}/kitti_scans)
  add_test(NAME apps.run_localize_on_a_saved_map
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/localize_run.sh $<TARGET_FILE:fieldslam>
                   ${FIELDSLAM_SHARED_DATA_DIR}/kitti_scans ${PROJECT_SOURCE_DIR}/configs/lidar_only.yaml
                   ${CMAKE_CURRENT_BINARY_DIR}/run_localize 6)
  set_tests_properties(apps.run_localize_on_a_saved_map PROPERTIES TIMEOUT 300 LABELS realdata)
  # The mappers' layers in the saved map, and `fieldslam map` writing them back out.
  add_test(NAME apps.map_carries_the_layers
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/map_layers.sh $<TARGET_FILE:fieldslam>
                   ${FIELDSLAM_SHARED_DATA_DIR}/kitti_scans ${PROJECT_SOURCE_DIR}/configs/lidar_only.yaml
                   ${CMAKE_CURRENT_BINARY_DIR}/map_layers)
  set_tests_properties(apps.map_carries_the_layers PROPERTIES TIMEOUT 300 LABELS realdata)
  # A real scan replaced by one from elsewhere: flagged in run.log and diagnostics.json.
  add_test(NAME apps.run_flags_a_scan_from_elsewhere
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/suspect_scan.sh $<TARGET_FILE:fieldslam>
                   ${FIELDSLAM_SHARED_DATA_DIR}/kitti_raw_excerpt
                   ${FIELDSLAM_SHARED_DATA_DIR}/kitti_scans/000003.bin
                   ${PROJECT_SOURCE_DIR}/configs/lidar_only.yaml
                   ${CMAKE_CURRENT_BINARY_DIR}/suspect_scan)
  set_tests_properties(apps.run_flags_a_scan_from_elsewhere PROPERTIES TIMEOUT 300 LABELS realdata)
  # GNSS fusion as a dataset run: another system's trajectory plus a real GPS log.
  add_test(NAME apps.run_fuses_kitti00_odometry_and_gps
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/kitti00_gps_run.sh $<TARGET_FILE:fieldslam>
                   ${PROJECT_SOURCE_DIR}/configs/kitti00_gps_odometry.yaml
                   ${FIELDSLAM_SHARED_DATA_DIR}/kitti00_gps
                   ${CMAKE_CURRENT_BINARY_DIR}/kitti00_gps_run)
  set_tests_properties(apps.run_fuses_kitti00_odometry_and_gps PROPERTIES TIMEOUT 300 LABELS realdata)
  fieldslam_realdata_cli_test(run_localize_without_map 3 "estimator.map.*name the saved map"
                     $<TARGET_FILE:fieldslam> run --config ${PROJECT_SOURCE_DIR}/configs/lidar_only.yaml
                     --dataset ${FIELDSLAM_SHARED_DATA_DIR}/kitti_scans --set estimator.mode=localize
                     --out ${CMAKE_CURRENT_BINARY_DIR}/run_localize_without_map)
  fieldslam_realdata_cli_test(run_localize_missing_map 5 "/nonexistent/map.fsmap"
                     $<TARGET_FILE:fieldslam> run --config ${PROJECT_SOURCE_DIR}/configs/lidar_only.yaml
                     --dataset ${FIELDSLAM_SHARED_DATA_DIR}/kitti_scans --set estimator.mode=localize
                     --set estimator.map=/nonexistent/map.fsmap
                     --out ${CMAKE_CURRENT_BINARY_DIR}/run_localize_missing_map)
endif()
if(EXISTS ${FIELDSLAM_SHARED_DATA_DIR}/kitti06_stereo)
  add_test(NAME apps.run_localize_stereo_on_a_saved_map
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/localize_run.sh $<TARGET_FILE:fieldslam>
                   ${FIELDSLAM_SHARED_DATA_DIR}/kitti06_stereo ${PROJECT_SOURCE_DIR}/configs/kitti_stereo.yaml
                   ${CMAKE_CURRENT_BINARY_DIR}/run_localize_stereo 51)
  set_tests_properties(apps.run_localize_stereo_on_a_saved_map PROPERTIES TIMEOUT 300 LABELS realdata)
endif()
# No line of Ceres or glog on stderr (simulate, run, eval); with the real scans, Ceres' rank
# deficiency warning of a degenerate window kept in run.log and printed only with -v.
if(EXISTS ${FIELDSLAM_SHARED_DATA_DIR}/kitti_raw_excerpt AND EXISTS ${FIELDSLAM_SHARED_DATA_DIR}/kitti_scans)
  add_test(NAME apps.no_glog_on_stderr
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/no_glog_on_stderr.sh $<TARGET_FILE:fieldslam>
                   ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/no_glog
                   ${FIELDSLAM_SHARED_DATA_DIR}/kitti_raw_excerpt
                   ${FIELDSLAM_SHARED_DATA_DIR}/kitti_scans/000003.bin)
  set_tests_properties(apps.no_glog_on_stderr PROPERTIES TIMEOUT 300 LABELS realdata)
else()
  add_test(NAME apps.no_glog_on_stderr
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/no_glog_on_stderr.sh $<TARGET_FILE:fieldslam>
                   ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/no_glog)
  set_tests_properties(apps.no_glog_on_stderr PROPERTIES TIMEOUT 300 LABELS unit)
endif()
fieldslam_cli_test(run_no_dataset_option 2 "--dataset is required"
                   $<TARGET_FILE:fieldslam> run --config ${PROJECT_SOURCE_DIR}/configs/sim_imu_gnss.yaml
                   --out ${CMAKE_CURRENT_BINARY_DIR}/run_missing)

# The water layer end to end on the irrigation paper's two simulated canals, three seeds each
# (`fieldslam simulate` + `fieldslam run --config configs/canal_water.yaml`).
fieldslam_add_test(apps_water_layer SOURCES water_layer_test.cpp
                   LIBS nlohmann_json::nlohmann_json TIMEOUT 600 LABEL scenario)
target_compile_definitions(apps_water_layer PRIVATE FIELDSLAM_BIN="$<TARGET_FILE:fieldslam>"
                                                    FIELDSLAM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(apps_water_layer fieldslam)

# Sweeps (docs/EXPERIMENTS.md): a plan's mistakes are refused before any run, naming its line;
# the 2 x 2 example plan over two simulated forests and the KITTI 00 scans, locally, killed and
# resumed, through GNU parallel and a Slurm array's lines.
set(SWEEP_PLANS ${CMAKE_CURRENT_SOURCE_DIR}/sweep_plans)
fieldslam_cli_test(sweep_plan_unknown_key 3 "bad_key.yaml:8: 'lidar.source_voxel': unknown key.*did you mean 'source_voxel_m'"
                   $<TARGET_FILE:fieldslam> sweep --plan ${SWEEP_PLANS}/bad_key.yaml
                   --out ${CMAKE_CURRENT_BINARY_DIR}/sweep_bad_key)
fieldslam_cli_test(sweep_plan_wrong_type 3 "bad_type.yaml:8: 'backend.window_size': expected an integer, got 'ten'"
                   $<TARGET_FILE:fieldslam> sweep --plan ${SWEEP_PLANS}/bad_type.yaml
                   --out ${CMAKE_CURRENT_BINARY_DIR}/sweep_bad_type)
fieldslam_cli_test(sweep_plan_unknown_dataset 3 "unknown_dataset.yaml:7: dataset 'missing': .*no_such_dataset: dataset folder does not exist"
                   $<TARGET_FILE:fieldslam> sweep --plan ${SWEEP_PLANS}/unknown_dataset.yaml
                   --out ${CMAKE_CURRENT_BINARY_DIR}/sweep_unknown_dataset)
fieldslam_cli_test(sweep_collect_not_a_sweep 5 "sweep.json.*not a sweep folder"
                   $<TARGET_FILE:fieldslam> sweep collect ${CMAKE_CURRENT_SOURCE_DIR})
if(EXISTS ${FIELDSLAM_SHARED_DATA_DIR}/kitti_scans AND EXISTS ${FIELDSLAM_SHARED_DATA_DIR}/kitti_gt)
  add_test(NAME apps.sweep_local_resumed_parallel_slurm
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/sweep_run.sh $<TARGET_FILE:fieldslam>
                   ${PROJECT_SOURCE_DIR}/configs/sweeps/lidar_voxel_window.yaml
                   ${CMAKE_CURRENT_BINARY_DIR}/sweep_run)
  set_tests_properties(apps.sweep_local_resumed_parallel_slurm PROPERTIES TIMEOUT 600
                       LABELS realdata)
endif()

# The semantic map end to end on simulated forests (`fieldslam simulate` + `fieldslam run
# --config configs/forest_semantic.yaml`): three seeds with label images, one with corrupted
# labels (Bayesian against highest-confidence fusion) and colour images (the classical labeler).
fieldslam_add_test(apps_semantic_map SOURCES semantic_map_test.cpp
                   LIBS nlohmann_json::nlohmann_json TIMEOUT 600 LABEL scenario)
target_compile_definitions(apps_semantic_map PRIVATE FIELDSLAM_BIN="$<TARGET_FILE:fieldslam>"
                                                     FIELDSLAM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(apps_semantic_map fieldslam)

# The terrain mapper end to end (`fieldslam simulate` + `fieldslam run --config
# configs/{forest,field}_terrain.yaml`): DEM RMSE and ground accuracy on three seeds each.
fieldslam_add_test(apps_terrain_run SOURCES terrain_run_test.cpp
                   LIBS fieldslam::io fieldslam::eval fieldslam::sim TIMEOUT 300 LABEL scenario)
target_compile_definitions(apps_terrain_run PRIVATE FIELDSLAM_BIN="$<TARGET_FILE:fieldslam>"
                                                    FIELDSLAM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(apps_terrain_run fieldslam)

# `fieldslam terrain` (docs/TERRAIN.md): the airborne sample end to end, bad input refused.
if(EXISTS ${FIELDSLAM_SHARED_DATA_DIR}/terrain/csf_sample.ply)
  fieldslam_realdata_cli_test(terrain_csf_sample 0 "ground fraction: 0\\.43"
                              $<TARGET_FILE:fieldslam> terrain
                              --cloud ${FIELDSLAM_SHARED_DATA_DIR}/terrain/csf_sample.ply
                              --config ${PROJECT_SOURCE_DIR}/configs/terrain_airborne.yaml
                              --out ${CMAKE_CURRENT_BINARY_DIR}/terrain_csf_sample)
endif()
fieldslam_cli_test(terrain_empty_cloud 4 "terrain_empty.ply: the cloud has no finite points"
                   $<TARGET_FILE:fieldslam> terrain --cloud ${FIXTURES}/terrain_empty.ply
                   --out ${CMAKE_CURRENT_BINARY_DIR}/terrain_empty)
fieldslam_cli_test(terrain_gsd_zero 3 "terrain.grid.gsd_m': value 0 is out of range"
                   $<TARGET_FILE:fieldslam> terrain --cloud ${FIXTURES}/terrain_empty.ply
                   --out ${CMAKE_CURRENT_BINARY_DIR}/terrain_empty --set terrain.grid.gsd_m=0)
fieldslam_cli_test(terrain_missing_cloud 5 "does not exist"
                   $<TARGET_FILE:fieldslam> terrain --cloud /nonexistent.ply
                   --out ${CMAKE_CURRENT_BINARY_DIR}/terrain_empty)

# `fieldslam vegetation` (docs/VEGETATION.md): the terrestrial pine plot (14 trees, about 5 s),
# a plot with no trees (a clear message, empty outputs, exit 0), bad arguments refused.
if(EXISTS ${FIELDSLAM_SHARED_DATA_DIR}/terrain/forest_plot/LPine1_demo.ply)
  fieldslam_realdata_cli_test(vegetation_pine_plot 0 "trees: 14\n"
                              $<TARGET_FILE:fieldslam> vegetation
                              --cloud ${FIELDSLAM_SHARED_DATA_DIR}/terrain/forest_plot/LPine1_demo.ply
                              --config ${PROJECT_SOURCE_DIR}/configs/vegetation_forest_tls.yaml
                              --out ${CMAKE_CURRENT_BINARY_DIR}/vegetation_pine_plot)
endif()
fieldslam_cli_test(vegetation_no_trees 0 "no vegetation: no point is more than .* m above the DEM \\(a plot with no trees\\) \\(empty outputs written\\)"
                   $<TARGET_FILE:fieldslam> vegetation --cloud ${FIXTURES}/vegetation_bare_ground.ply
                   --out ${CMAKE_CURRENT_BINARY_DIR}/vegetation_no_trees)
fieldslam_cli_test(vegetation_bad_set 3 "reads only vegetation.\\* and terrain.\\* keys"
                   $<TARGET_FILE:fieldslam> vegetation --cloud ${FIXTURES}/vegetation_bare_ground.ply
                   --out ${CMAKE_CURRENT_BINARY_DIR}/vegetation_no_trees --set lidar.x=1)
fieldslam_cli_test(vegetation_empty_cloud 4 "terrain_empty.ply: the cloud has no finite points"
                   $<TARGET_FILE:fieldslam> vegetation --cloud ${FIXTURES}/terrain_empty.ply
                   --out ${CMAKE_CURRENT_BINARY_DIR}/vegetation_empty)

# The tree stage end to end (`fieldslam run --config configs/forest_vegetation.yaml` on cached
# forest flights, the vegetation mapper): detection, stem position and DBH on four seeds.
fieldslam_add_test(apps_vegetation_forest SOURCES vegetation_forest_test.cpp
                   LIBS fieldslam::io fieldslam::sim FLIGHTS TIMEOUT 300 LABEL scenario)
target_compile_definitions(apps_vegetation_forest PRIVATE FIELDSLAM_BIN="$<TARGET_FILE:fieldslam>"
                                                        FIELDSLAM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(apps_vegetation_forest fieldslam)

# Plants from the simulated sonar gantry, the user's path: simulate -> dataset info ->
# vegetation --mode plants, and bad sonar input (plant_sonar_cli.sh; about 2 s).
add_test(NAME apps.plant_sonar_cli
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/plant_sonar_cli.sh $<TARGET_FILE:fieldslam>
                 ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/plant_sonar_cli)
set_tests_properties(apps.plant_sonar_cli PROPERTIES TIMEOUT 120 LABELS scenario)

fieldslam_scale_test_timeouts()
