dataset:
  stereo: false
