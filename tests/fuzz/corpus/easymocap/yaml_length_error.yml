%YAML:1.0
---
names:
  - "cam0"
  - "cam1"
K_cam0: !!opencv-matrix
  rows: 3
  :ols: 3
  dt: d
  data: [60., 0., 32., 0., 60., 24., 0., 0., 1.]
dist_cam0: !!opencv-matrix
  rows: 1
  cols: 5
  dt: d
  data: [0., -0.002, 0., 0., 0.]
H_cam0: 48
W_cam0: 64
K_cam1: !!opencv-matrix
  rows: 3
  cols: 3
  dt: d
  data: [60., 0., 32., 0., 60., 24., 0., 0., 1.]
dist_cam1: !!opencv-matrix
  rows: 1
  cols: 5
  dt: d
  data: [0.01, -0.002, 0., 0., 0.]
H_cam1e309: 48
W_cam1: 64
#extri
%YAML:1.0
---
names:
  - "cam0"
  - "cam1"
R_cam0: !!opencv-matrix
  rows: 3
  cols: 1
  dt: d
  dat: [1.24590055552, 1.24590055552, -1.1851619313]
Rot_cam0: !!opencv-matrix
  rows: 3
  cols: 3
  dt: d
  data: [0., 1., -0., 0.0499376169439, -0., -0.998752338878, -0.998752338878, 0., -0.0499376169439]
T_cam0: !!opencv-matrix
  rows: 3
  cols: 1
  dt: d
  darows: 3
  cols: 3
  dt: d
  data: [-1.22464679915e-16, -1., 0., -0.0499376169439, 6.11559427474e-18, -0.998752338878, 0.998752338878, -1.22311885495e-16, -0.0499376169439]
T_cam1: !!opencv-matrix
  rows: 3
  cols: 1
  dt: d
  data: [0., 0.998752338878, 4.05493449584]
