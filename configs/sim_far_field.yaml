# fieldslam simulate: a far-field stereo run at KITTI's camera geometry. A platform holding its
# attitude moves at 20 m/s, 2 m above a 40 m wide stretch of water between tree-covered valley
# sides; the water is nearly textureless, so most stereo points lie 20-150 m away (median
# disparity ~6 px at f = 718.9 px, b = 0.54 m, as on a KITTI highway drive).
#   fieldslam simulate --config configs/sim_far_field.yaml --out FAR
#   fieldslam run --config configs/sim_stereo_imu.yaml --dataset FAR --out OUT
sim:
  world: far_field
  seed: 1
  duration_s: 20.0
  far_field:
    length_m: 400.0
    water_half_width_m: 20.0
    extent_m: 150.0
    trees_per_ha: 40.0
  trajectory:
    type: straight
    speed_mps: 20.0
    height_m: 2.0
  gnss:
    enabled: false
  lidar:
    enabled: false
  camera:
    width: 1241
    height: 376
    fx: 718.856
    fy: 718.856
    cx: 607.1928
    cy: 185.2157
    baseline_m: 0.54
    supersampling: 2
    write_labels: false
    # Level, looking forward (camera z along body x).
    T_body_sensor: [0.0, 0.27, 0.0, -90.0, 0.0, -90.0]
