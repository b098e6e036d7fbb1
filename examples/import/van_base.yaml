# BASE for `leverarm import`: the van of examples/van_two_stations.yaml from its drawing
# (markers, targets, tilt, IMU and sensors), without stations. TS1.gsi and TS2.gsi beside it are
# that survey's two set-ups as a Leica GSI-16 dump (gon, 0.01 mm); TS2.gsi marks its own set-up
# with a code block, TS1.gsi is named after its file. Try:
#   leverarm import gsi examples/import/TS1.gsi examples/import/TS2.gsi \
#       --into examples/import/van_base.yaml -o van.yaml
#   leverarm solve van.yaml
#   leverarm export van.yaml --to novatel
format: leverarm/1
title: "Survey van: two set-ups, two GNSS antennas and an odometer, IMU tilt from its own attitude"
angle_unit: gon
frame: FRD
instrument: {distance_mm: 1, distance_ppm: 1.5, direction_arcsec: 1, zenith_arcsec: 1, centering_mm: 0.05}
markers:
  M1: [-0.2, -0.15, -0.1]
  M2: [-0.2, -0.15, 0.1]
  M3: [-0.2, 0.15, -0.1]
  M4: [-0.2, 0.15, 0.1]
  M5: [0.2, -0.15, -0.1]
  M6: [0.2, -0.15, 0.1]
  M7: [0.2, 0.15, -0.1]
  M8: [0.2, 0.15, 0.1]
  M9: [0.2, 0, 0]
  M10: [-0.2, 0, 0]
  M11: [0, 0.15, 0]
  M12: [0, -0.15, 0]
targets:
  S1: ~
  S2: ~
  S3: ~
tilt: {roll: 0.323, pitch: -0.5659, sigma: 0.0111}
imu:
  origin: [0.01, -0.02, 0.03]
  rpy: [0, 0, 200]
sensors:
  GNSS1:
    point: S1
    offset: [0, 0, 0.0621]
    type: gnss
    antenna: {type: "LVA_GEODETIC1 NONE", atx: ../antennas/leverarm_demo.atx, frequency: G01}
  GNSS2: {point: S2, offset: [0, 0, 0], type: gnss, antenna: {pco_mm: [-0.8, 1.1, 24.6]}}
  ODO: {point: S3, offset: [0, 0, 0], type: odometer}
options:
  estimator: snooping
  alpha_global: 0.05
  power: 0.8
  confidence: 0.95
  convergence_mm: 0.001
  max_iterations: 50
  huber_k: 1.5
  danish_k: 2
