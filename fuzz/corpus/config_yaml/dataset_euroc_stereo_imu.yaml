dataset:
  lidar: false
  gnss: false
