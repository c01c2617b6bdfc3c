dataset:
  stereo: false
  gnss: false
  labels: true
