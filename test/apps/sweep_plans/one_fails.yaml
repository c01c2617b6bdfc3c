# Two variants on the KITTI 00 scans: the LiDAR runs, the stereo frontend has no stereo
# calibration there and its run fails: recorded with its error, the other goes on.
base_config: ../../../configs/lidar_only.yaml
datasets:
  - name: kitti00
    path: ../../../../shared/data/kitti_scans
variants:
  - {estimator.frontends: [visual]}
  - {estimator.frontends: [lidar]}
