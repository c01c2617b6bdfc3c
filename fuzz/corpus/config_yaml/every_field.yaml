fuzz:
  flag: true
  count: 7
  stamp_ns: 1403636579763555584
  rate_hz: 2.5e1
  label: "quoted \" text"
  offsets: [1, -2.5, 1e300]
  names: [a, 'b c']
  items:
    - {name: first, weight: 2, xyz: [1, 2, 3]}
    - name: second
  old_inner: {level: -2, mode: slow}
old_name:
  mode: off
dataset:
  format: euroc
  euroc: {stereo_sync_tolerance_ns: 1000}
