# IMU + GNSS on a simulated flight (fieldslam simulate; e.g. configs/sim_canal_small.yaml with
# --set sim.lidar.enabled=false --set sim.camera.enabled=false):
#   fieldslam run --config configs/sim_imu_gnss.yaml --dataset <sim dataset> --out <folder>
# The IMU noise defaults are the simulator's IMU model; the world is gravity-aligned by the IMU,
# so the GNSS alignment (auto) estimates yaw and translation.
dataset:
  lidar: false
  stereo: false
estimator:
  frontends: [imu, gnss]
backend:
  window_size: 10
  final_batch: true
gnss:
  alignment: auto
  # The simulator's antenna (mav0/gnss0/sensor.yaml, sim.gnss.lever_arm_m): 0.15 m above the
  # body (imu0) origin.
  lever_arm_m: [0.0, 0.0, 0.15]
