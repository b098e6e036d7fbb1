format: leverarm/1
title: "Test car: where to set up (plan --suggest), one hand-placed station to compare"
angle_unit: deg
frame: FRD
instrument: {distance_mm: 1.0, distance_ppm: 1.5, direction_arcsec: 1.0, zenith_arcsec: 1.0, centering_mm: 0.3}
markers:
  F1: [0.15, -0.10, 0.00]
  F2: [0.15, 0.10, 0.00]
  F3: [0.15, 0.00, -0.08]
  B1: [-0.15, -0.10, 0.00]
  B2: [-0.15, 0.10, 0.00]
  B3: [-0.15, 0.00, -0.08]
  L1: [0.05, -0.12, -0.04]
  L2: [-0.05, -0.12, -0.04]
  R1: [0.05, 0.12, -0.04]
  R2: [-0.05, 0.12, -0.04]
targets:
  GNSS: [0.40, -0.30, -1.10]
  ODO: [-1.20, 0.75, 0.30]
stations:
  - name: HAND
    approx: [3.0, 2.5, -1.0]
    observations:
      - F1
      - F2
      - F3
      - R1
      - R2
      - GNSS
      - ODO
candidates:
  ring: {radius: 4.0, count: 16, z: -1.0}
  normals:
    F1: [1, 0, 0]
    F2: [1, 0, 0]
    F3: [1, 0, 0]
    B1: [-1, 0, 0]
    B2: [-1, 0, 0]
    B3: [-1, 0, 0]
    L1: [0, -1, 0]
    L2: [0, -1, 0]
    R1: [0, 1, 0]
    R2: [0, 1, 0]
  max_incidence: 70
