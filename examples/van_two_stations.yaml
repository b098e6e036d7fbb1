# A survey van: the IMU on a plate behind the driver, two GNSS antennas and an odometer wheel
# centre, measured from two instrument set-ups. Every key of a multi-station survey is used:
#  - angle_unit gon; instrument with distance_ppm and centering_mm (target centring);
#  - the second station's own instrument accuracy (an older total station, 2" directions);
#  - no approximate values at all (targets `~`, stations without `approx`): the tool finds them;
#  - the IMU's own roll and pitch during the survey as an observed tilt {roll, pitch, sigma};
#  - the IMU mounted backwards (imu rpy yaw 200 gon) at an origin off the marker frame's;
#  - a sensor offset: GNSS1's antenna reference point 62.1 mm below the prism centre (IMU axes);
#  - sensor types (two GNSS antennas, an odometer) for `leverarm export`, and the antennas'
#    phase-centre offsets: GNSS1's from an ANTEX file (invented numbers), GNSS2's given in mm;
#  - face-two rows (TS1's rows to S1), a prism constant and a per-row sigma (TS2's row to S3);
#  - options: iterative data snooping.
# Synthetic data: an IMU box 0.40 x 0.30 x 0.20 m with markers on corners and faces, 1 mm / 1"
# noise, rounded to 0.1 mm and 0.01 mgon (tests/support/synthetic_survey.cpp, seed 7).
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
stations:
  - name: TS1
    observations:
      - [M1, 6.9073, 140.65462, 112.82621]
      - [M2, 6.953, 140.64378, 114.61737]
      - [M3, 6.6426, 139.39091, 113.35737]
      - [M4, 6.6904, 139.38157, 115.21567]
      - [M5, 6.7491, 144.13589, 113.16433]
      - [M6, 6.7958, 144.12378, 114.99496]
      - [M7, 6.4803, 142.99096, 113.73689]
      - [M8, 6.5277, 142.9782, 115.63842]
      - [M9, 6.6391, 143.57025, 114.38105]
      - [M10, 6.7966, 140.03079, 114.00248]
      - [M11, 6.5826, 141.16231, 114.49406]
      - [M12, 6.8507, 142.36844, 113.90617]
      - [S1, 6.8736, 337.33622, 299.9474]
      - [S2, 7.4476, 142.85636, 107.38419]
      - [S3, 6.2277, 152.08374, 112.08733]
  - name: TS2
    instrument: {direction_arcsec: 2}
    observations:
      - [M1, 7.2734, 80.69931, 108.40911]
      - [M2, 7.3041, 80.71589, 110.13552]
      - [M3, 7.4485, 78.58213, 108.22353]
      - [M4, 7.4798, 78.59893, 109.91011]
      - [M5, 6.9543, 78.57795, 108.83107]
      - [M6, 6.9856, 78.59633, 110.63477]
      - [M7, 7.1379, 76.41864, 108.61841]
      - [M8, 7.1657, 76.43682, 110.37626]
      - [M9, 7.0598, 77.49254, 109.61818]
      - [M10, 7.376, 79.63644, 109.1725]
      - [M11, 7.3084, 77.53271, 109.28116]
      - [M12, 7.1291, 79.6719, 109.50142]
      - [S1, 7.5612, 81.98924, 96.47358]
      - [S2, 6.8941, 86.01173, 104.04482]
      - {target: S3, distance: 6.389, direction: 71.41003, zenith: 107.52778, sigma_distance_mm: 1.5, prism_constant_mm: -17.5}
tilt: {roll: 0.323, pitch: -0.5659, sigma: 0.0111}
imu:
  origin: [0.01, -0.02, 0.03]
  rpy: [0, 0, 200]
sensors:
  GNSS1:
    point: S1
    offset: [0, 0, 0.0621]
    type: gnss
    antenna: {type: "LVA_GEODETIC1 NONE", atx: antennas/leverarm_demo.atx, frequency: G01}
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
