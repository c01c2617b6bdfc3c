dataset:
  stereo: false
  gnss: false
