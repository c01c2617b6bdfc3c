# fieldslam simulate: the selective-spraying paper's sonar scan. A gantry carries an
# HC-SR04-like sonar 0.4 m above the soil in a raster (2 cm lanes, 0.25 m/s, 20 readings/s)
# over three crop rows of young plants (0.75 m rows, 0.14 m spacing, ~0.2 m tall, ~5 cm
# canopies), plus weeds; only the sonar is written. Plants: fieldslam vegetation --mode plants.
#   fieldslam simulate --config configs/sim_field_sonar.yaml --out SIM
#   fieldslam vegetation --mode plants --dataset SIM --out OUT
sim:
  world: field
  seed: 1
  duration_s: 780.0
  field:
    rows: 3
    row_length_m: 2.0
    row_spacing_m: 0.75
    plant_spacing_m: 0.14
    plant_height_m: 0.2
    plant_radius_m: 0.025
    plant_jitter_m: 0.01
    weeds_per_m2: 1.0
    margin_m: 0.5
    scan_margin_m: 0.1
  trajectory:
    type: gantry
    speed_mps: 0.25
    height_m: 0.45
    lane_spacing_m: 0.02
  imu:
    enabled: false
  gnss:
    enabled: false
  lidar:
    enabled: false
  camera:
    enabled: false
  sonar:
    enabled: true
    rate_hz: 20.0
    T_body_sensor: [0.0, 0.0, -0.05, 0.0, 90.0, 0.0]
  output:
    groundtruth_rate_hz: 50.0
