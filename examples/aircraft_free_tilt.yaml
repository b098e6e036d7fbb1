# An aircraft: the IMU in a fuselage that stands tilted on its gear, a lidar and a camera on a
# pod, measured from three set-ups. Keys used:
#  - frame FLU (x forward, y left, z up) and angle_unit rad;
#  - tilt free: the marker frame's roll and pitch are estimated from the markers;
#  - uncertain markers: every marker from a drawing with 0.3 mm tolerance (sigma_mm), M1 with
#    per-axis tolerances [sx, sy, sz]; the lever arms' sigmas include these tolerances;
#  - rows with a distance not measured (~);
#  - a sensor offset: the camera's projection centre 35 mm ahead of and 12 mm below its target;
#  - options: Huber's robust estimator, 99 % confidence regions.
# Synthetic data (tests/support/synthetic_survey.cpp, seed 11), rounded to 0.1 mm and 1e-7 rad.
format: leverarm/1
title: "Aircraft: IMU in a tilted fuselage, markers from a drawing with 0.3 mm tolerance"
angle_unit: rad
frame: FLU
instrument: {distance_mm: 1, direction_arcsec: 1, zenith_arcsec: 1}
markers:
  M1: {xyz: [-0.1999, -0.1502, -0.1001], sigma_mm: [0.2, 0.2, 0.5]}
  M2: {xyz: [-0.2001, -0.15, 0.1006], sigma_mm: [0.3, 0.3, 0.3]}
  M3: {xyz: [-0.1999, 0.1504, -0.0997], sigma_mm: [0.3, 0.3, 0.3]}
  M4: {xyz: [-0.1996, 0.15, 0.1002], sigma_mm: [0.3, 0.3, 0.3]}
  M5: {xyz: [0.1998, -0.1502, -0.1], sigma_mm: [0.3, 0.3, 0.3]}
  M6: {xyz: [0.2005, -0.1503, 0.1006], sigma_mm: [0.3, 0.3, 0.3]}
  M7: {xyz: [0.199, 0.1502, -0.1001], sigma_mm: [0.3, 0.3, 0.3]}
  M8: {xyz: [0.2006, 0.1494, 0.0996], sigma_mm: [0.3, 0.3, 0.3]}
  M9: {xyz: [0.1998, -0, 0.0004], sigma_mm: [0.3, 0.3, 0.3]}
  M10: {xyz: [-0.2, 0.0003, -0.0002], sigma_mm: [0.3, 0.3, 0.3]}
  M11: {xyz: [0, 0.1494, -0.0002], sigma_mm: [0.3, 0.3, 0.3]}
  M12: {xyz: [0.0004, -0.1501, 0], sigma_mm: [0.3, 0.3, 0.3]}
targets:
  S1: [-0.68694338949, -0.107699262186, 0.596557411352]
  S2: [-0.617489445032, -0.85687537267, 1.42967261214]
stations:
  - name: TS1
    approx: [4.51157666704, 5.2873510518, 1.42105516234]
    observations:
      - [M1, 7.2637, 4.7811036, 1.7702253]
      - [M2, ~, 4.7801411, 1.7431875]
      - [M3, 7.0464, 4.8098971, 1.7759673]
      - [M4, 7.0058, 4.808918, 1.7481255]
      - [M5, 7.0138, 4.7374446, 1.7794832]
      - [M6, 6.9721, 4.7364348, 1.7515131]
      - [M7, 6.7889, 4.7658895, 1.7860016]
      - [M8, 6.7468, 4.7648586, 1.7571328]
      - [M9, 6.8777, 4.7509202, 1.7685467]
      - [M10, 7.1343, 4.7947945, 1.7593938]
      - [M11, 6.8931, 4.7878199, 1.7668117]
      - [M12, 7.1154, 4.7591785, 1.7611131]
      - [S1, 7.4039, 4.8292043, 1.6722006]
      - [S2, 7.8872, 4.7586709, 1.5536329]
  - name: TS2
    approx: [-3.47783973927, 0.796423574542, 1.56037776349]
    observations:
      - [M1, 3.8557, 0.5116049, 2.0581952]
      - [M2, 3.7741, 0.5116861, 2.0104569]
      - [M3, ~, 0.4252646, 2.0663775]
      - [M4, 3.7052, 0.4255339, 2.017985]
      - [M5, 4.2072, 0.4815068, 2.0182755]
      - [M6, 4.1295, 0.4816472, 1.9738655]
      - [M7, 4.1456, 0.4036116, 2.0243222]
      - [M8, ~, 0.4038991, 1.9793683]
      - [M9, 4.1343, 0.4429927, 1.9994296]
      - [M10, 3.7795, 0.4689899, 2.0388444]
      - [M11, 3.9254, 0.4139715, 2.0213641]
      - [M12, 3.9887, 0.4957942, 2.0146229]
      - [S1, 3.1862, 0.5337955, 1.9285053]
      - [S2, 3.3441, 0.7438011, 1.6401109]
  - name: TS3
    approx: [-0.452244348503, -8.20581079978, 1.49377508103]
    observations:
      - [M1, 8.1311, 1.7399553, 1.7446473]
      - [M2, 8.0959, 1.7408359, 1.7203823]
      - [M3, 8.428, 1.73936, 1.7380783]
      - [M4, 8.3929, 1.7402033, 1.7146366]
      - [M5, 8.1509, 1.7897736, 1.7459883]
      - [M6, 8.1166, 1.7906701, 1.7217789]
      - [M7, ~, 1.7873881, 1.739391]
      - [M8, ~, 1.7882431, 1.7160042]
      - [M9, 8.2797, 1.7889911, 1.7307602]
      - [M10, ~, 1.7400869, 1.7294148]
      - [M11, 8.4156, 1.7638216, 1.7271007]
      - [M12, 8.1226, 1.7653283, 1.7332828]
      - [S1, 8.1008, 1.6874384, 1.6594036]
      - [S2, 7.3248, 1.6905034, 1.5478691]
tilt: free
imu:
  origin: [0.01, -0.02, 0.03]
  rpy: [0, 0, 0]
sensors:
  LIDAR: {point: S1, offset: [0, 0, 0]}
  CAMERA: {point: S2, offset: [0.035, 0, -0.012]}
options:
  estimator: huber
  alpha_global: 0.05
  power: 0.8
  confidence: 0.99
  convergence_mm: 0.001
  max_iterations: 50
  huber_k: 1.5
  danish_k: 2
