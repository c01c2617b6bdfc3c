# fieldslam simulate: ultrasonic ranger (beam along sensor x)
sensor_type: sonar
T_BS:
  cols: 4
  rows: 4
  data: [0.0, 0.0, 1.0, 0.0, 0.0, 1.0, 0.0, 0.0, -1.0, 0.0, 0.0, -0.1, 0.0, 0.0, 0.0, 1.0]
rate_hz: 20
cone_deg: 15
min_range_m: 0.02
max_range_m: 4
