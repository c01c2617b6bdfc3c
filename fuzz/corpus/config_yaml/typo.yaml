dataset:
  formt: kitti
