# Simav & Akdogan (2022), Tables 1-3, with ONE correction: marker L-11's z coordinate.
# Everything else is exactly as printed (see as_printed.yaml beside this file).
#
# Table 1 prints L-11 at z = -0.0130 m. It must be -0.1820 m:
#  1. Outlier test. `leverarm solve as_printed.yaml` gives L-11's zenith angle w = 1030 (critical
#     value 3.29 for alpha0 = 0.001), a residual of 0.83 deg; the next largest |w| is 85.
#  2. The casing's pattern. Markers come in pairs at one x, top and bottom: L-4/L-5, L-6/L-7,
#     L-8/L-9 at z = -0.0050 / -0.1820. L-10 is the top of the fourth pair (x = -0.3323); L-11 at
#     the same x with z = -0.0130 would be the only unpaired one, and -0.0130 is the height of
#     L-1 and L-12 (first line of the three-marker columns), i.e. a copying slip.
#  3. The observation itself. L-11's zenith angle 95.3436 deg matches the bottom markers L-5, L-7,
#     L-9 (95.352, 95.351, 95.347 deg at z = -0.182), not L-1 or L-12 (96.238, 96.228 deg at
#     z = -0.013); its direction 91.0961 deg sits 0.0078 deg below L-10's, as L-5/L-7/L-9 do
#     below L-4/L-6/L-8 (0.0067, 0.0086, 0.0086 deg).
#  4. With z = -0.1820 the a posteriori sigma0 falls from 146.2 to 9.49 (vTPv 4506.8, 50 dof).
# The remaining sigma0 of 9.5 is not a blunder: the residuals trend along the casing (see
# docs/validation.md); tilt and marker tolerances are examined there.
#
# Source:
# Simav, M. & Akdogan, Y. A. (2022). Lever arm determination via 3D triangulation.
# Harita Dergisi 168: 38-44. Tables 1-3, transcribed exactly as printed
# (Table 1 coordinates converted from cm to m; nothing else changed).
# Marker frame: origin at the IMU casing's front-left corner (point L-F),
# x forward, y right, z down (FRD).
format: leverarm/1
title: Simav & Akdogan (2022), iNAT-RQH IMU and Topcon OS-103, L-11 corrected
angle_unit: deg
frame: FRD

instrument:                    # Table 3: a priori standard deviations
  distance_mm: 3
  direction_arcsec: 3
  zenith_arcsec: 3

markers:                       # Table 1: fixed reference points on the IMU casing [m]
  L-F:  [ 0.0000, 0.0000,  0.0000]
  L-1:  [-0.0273, 0.0025, -0.0130]
  L-2:  [-0.0273, 0.0025, -0.0930]
  L-3:  [-0.0273, 0.0025, -0.1730]
  L-4:  [-0.0473, 0.0025, -0.0050]
  L-5:  [-0.0473, 0.0025, -0.1820]
  L-6:  [-0.1423, 0.0025, -0.0050]
  L-7:  [-0.1423, 0.0025, -0.1820]
  L-8:  [-0.2373, 0.0025, -0.0050]
  L-9:  [-0.2373, 0.0025, -0.1820]
  L-10: [-0.3323, 0.0025, -0.0050]
  L-11: [-0.3323, 0.0025, -0.1820]   # printed -0.0130: see the header
  L-12: [-0.3523, 0.0025, -0.0130]
  L-13: [-0.3523, 0.0025, -0.0930]
  L-14: [-0.3523, 0.0025, -0.1730]
  L-B:  [-0.3800, 0.0000,  0.0000]
  T-1:  [-0.0955, 0.0485, -0.2020]
  T-2:  [-0.1855, 0.0485, -0.2020]

targets:                       # Table 1: unknown points, with the paper's approximate coordinates [m]
  Reflector: [-0.1240, 0.0386, -1.4000]

stations:
  - name: Standing
    approx: [-0.3650, -10.8500, -1.2050]
    observations:              # Table 2: target, slant distance [m], horizontal direction [deg], zenith angle [deg]
      - [L-F,       10.851, 89.336667, 96.310000]
      - [L-1,       10.853, 89.483611, 96.238056]
      - [L-2,       10.847, 89.479167, 95.818333]
      - [L-3,       10.844, 89.474444, 95.396667]
      - [L-4,       10.852, 89.588889, 96.282222]
      - [L-5,       10.845, 89.582222, 95.352222]
      - [L-6,       10.853, 90.095000, 96.278333]
      - [L-7,       10.839, 90.086389, 95.351389]
      - [L-8,       10.851, 90.597222, 96.275833]
      - [L-9,       10.838, 90.588611, 95.347222]
      - [L-10,      10.843, 91.103889, 96.271111]
      - [L-11,      10.838, 91.096111, 95.343611]
      - [L-12,      10.843, 91.208333, 96.227500]
      - [L-13,      10.842, 91.206667, 95.806667]
      - [L-14,      10.838, 91.201945, 95.384167]
      - [L-B,       10.841, 91.362778, 96.299722]
      - [T-1,       10.873, 89.869722, 95.248889]
      - [T-2,       10.872, 90.346111, 95.242500]
      - [Reflector, 10.866, 90.023056, 87.895000]

imu:                           # Section 3: the sensor intersection point (IMU navigation origin)
  origin: [-0.1210, 0.1275, -0.1160]   # in the marker frame: L-F lies at [0.1210, -0.1275, 0.1160] from it

sensors:
  GNSS: {point: Reflector}     # the reflector stands in for the GNSS antenna

# Published results (Table 4), for comparison only, marker frame [m]:
#   true value (tape, caliper, laser meter): [-0.125, 0.066, -1.554]
#   paper's best estimate:                   [-0.127, 0.070, -1.551]
