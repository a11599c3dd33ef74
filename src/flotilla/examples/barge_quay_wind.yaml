# The barge at the quay of barge_quay.yaml in an off-quay gusty wind and a current along the quay
# (current and wind example): the same lines and fenders, the wind (NPD spectrum, 1-hour mean
# 20 m/s at 10 m) going to -y pulls the barge off the fenders onto its lines, a 0.6 m/s current
# along the quay. Dimensionless OCIMF-style coefficients (directions where the relative flow goes,
# body axes, 0-180 deg mirrored): wind on the hull's 2 m freeboard and a 6 m deck cargo over 60 m
# (frontal 220 m^2, lateral 543 m^2), current on L T = 503 m^2 (shallow water: lateral C_y 0.7),
# the current's yaw-rate term from strip theory, rho C_y T L^4 / 64. Mild swell along the quay.
# The run starts from the static equilibrium in the mean wind and the current.
name: barge_quay_wind
description: "Barge at a quay in an off-quay NPD-gusty wind (20 m/s) and a 0.6 m/s current along it: lines and fenders"
environment:
  water_depth: 30.0
  water_density: 1025.0
  gravity: 9.81
  current: {speed: 0.6, direction: 0.0, profile: [[0.0, 1.0], [-30.0, 0.7]]}
  wind: {speed: 20.0, direction: -90.0, reference_height: 10.0, spectrum: npd, seed: 7}
hydrodynamics:
  database: data/barge.nc
bodies:
  - name: barge
    mass: 14.14e6                        # rho V = 1025 x 91.44 x 27.43 x 5.5
    center_of_gravity: [0.0, 0.0, 0.5]   # KG 6.0 m; deck 2.0 m above the water line (depth 7.5 m)
    radii_of_gyration: [9.6, 22.9, 23.8] # 0.35 B, 0.25 L, 0.26 L
    geometry: {box: {length: 91.44, beam: 27.43, draft: 5.5}}
    additional_damping:
      linear: [0.0, 0.0, 0.0, 1.35e8, 0.0, 0.0]   # roll: about 5 % of critical (viscous, not in the BEM)
    wind_load:
      table: [[0, 0.800, 0.000, 0, 0, 0, 0.000], [15, 0.773, 0.233, 0, 0, 0, 0.040], [30, 0.693, 0.450, 0, 0, 0, 0.069], [45, 0.566, 0.636, 0, 0, 0, 0.080], [60, 0.400, 0.779, 0, 0, 0, 0.069], [75, 0.207, 0.869, 0, 0, 0, 0.040], [90, 0.000, 0.900, 0, 0, 0, 0.000], [105, -0.207, 0.869, 0, 0, 0, -0.040], [120, -0.400, 0.779, 0, 0, 0, -0.069], [135, -0.566, 0.636, 0, 0, 0, -0.080], [150, -0.693, 0.450, 0, 0, 0, -0.069], [165, -0.773, 0.233, 0, 0, 0, -0.040], [180, -0.800, 0.000, 0, 0, 0, -0.000]]
      symmetric: true
      dimensionless: {areas: [220.0, 543.0, 2508.0], length: 91.44}
      load_point: [0.0, 0.0, 4.0]        # the centre of the windage above the CoG (hull freeboard and cargo)
    current_load:
      table: [[0, 0.060, 0.000, 0, 0, 0, 0.000], [15, 0.058, 0.181, 0, 0, 0, 0.050], [30, 0.052, 0.350, 0, 0, 0, 0.087], [45, 0.042, 0.495, 0, 0, 0, 0.100], [60, 0.030, 0.606, 0, 0, 0, 0.087], [75, 0.016, 0.676, 0, 0, 0, 0.050], [90, 0.000, 0.700, 0, 0, 0, 0.000], [105, -0.016, 0.676, 0, 0, 0, -0.050], [120, -0.030, 0.606, 0, 0, 0, -0.087], [135, -0.042, 0.495, 0, 0, 0, -0.100], [150, -0.052, 0.350, 0, 0, 0, -0.087], [165, -0.058, 0.181, 0, 0, 0, -0.050], [180, -0.060, 0.000, 0, 0, 0, -0.000]]
      symmetric: true
      dimensionless: {areas: [503.0, 503.0, 2508.0], length: 91.44}
      load_point: [0.0, 0.0, -3.25]      # mid-draft
      reference_z: -2.75
      yaw_rate_coefficient: 4.9e9
connections:
  # polyester: T = 2.0e5 e + 2.0e4 e^2 + 1.0e3 e^3 [N], e the strain in %, fitted to 15 % (5.5 MN);
  # minimum breaking load 6 MN. Fairleads on the deck edge, bollards on the quay 1 m higher.
  - {type: hawser, name: bow1,    body: barge, point: [45.72, 10.0, 2.0],   anchor: [85.0, 27.065, 3.0],  tension_curve: &polyester {polynomial: [2.0e5, 2.0e4, 1.0e3], of: strain_percent, valid_to: 15.0}, pretension: 2.0e5, damping: 2.0e4, breaking_load: 6.0e6}
  - {type: hawser, name: bow2,    body: barge, point: [45.72, 6.0, 2.0],    anchor: [75.0, 27.065, 3.0],  tension_curve: *polyester, pretension: 2.0e5, damping: 2.0e4, breaking_load: 6.0e6}
  - {type: hawser, name: stern1,  body: barge, point: [-45.72, 10.0, 2.0],  anchor: [-85.0, 27.065, 3.0], tension_curve: *polyester, pretension: 2.0e5, damping: 2.0e4, breaking_load: 6.0e6}
  - {type: hawser, name: stern2,  body: barge, point: [-45.72, 6.0, 2.0],   anchor: [-75.0, 27.065, 3.0], tension_curve: *polyester, pretension: 2.0e5, damping: 2.0e4, breaking_load: 6.0e6}
  - {type: hawser, name: breast1, body: barge, point: [30.0, 13.715, 2.0],  anchor: [30.0, 27.065, 3.0],  tension_curve: *polyester, pretension: 2.0e5, damping: 2.0e4, breaking_load: 6.0e6}
  - {type: hawser, name: breast2, body: barge, point: [-30.0, 13.715, 2.0], anchor: [-30.0, 27.065, 3.0], tension_curve: *polyester, pretension: 2.0e5, damping: 2.0e4, breaking_load: 6.0e6}
  - {type: hawser, name: spring1, body: barge, point: [10.0, 13.715, 2.0],  anchor: [-20.0, 27.065, 3.0], tension_curve: *polyester, pretension: 2.0e5, damping: 2.0e4, breaking_load: 6.0e6}
  - {type: hawser, name: spring2, body: barge, point: [-10.0, 13.715, 2.0], anchor: [20.0, 27.065, 3.0],  tension_curve: *polyester, pretension: 2.0e5, damping: 2.0e4, breaking_load: 6.0e6}
  # pneumatic fenders 3.3 m x 6.5 m, 50 kPa: reaction in % of deflection (of the 3.3 m diameter),
  # rated 3.1 MN at 60 %; on the quay face, 5 cm off the barge's side at rest
  - {type: fender, name: fender1, body: barge, point: [36.0, 13.715, 0.0],  plane_point: [36.0, 17.065, 0.0],  plane_normal: [0, -1, 0], height: 3.3, force_curve: &pneumatic {deflection_percent: [0, 5, 10, 20, 30, 40, 50, 60, 65, 70], force: [0, 1.24e5, 3.41e5, 8.37e5, 1.33e6, 1.83e6, 2.36e6, 3.10e6, 3.66e6, 4.53e6]}, friction: 0.3, damping: 5.0e4}
  - {type: fender, name: fender2, body: barge, point: [12.0, 13.715, 0.0],  plane_point: [12.0, 17.065, 0.0],  plane_normal: [0, -1, 0], height: 3.3, force_curve: *pneumatic, friction: 0.3, damping: 5.0e4}
  - {type: fender, name: fender3, body: barge, point: [-12.0, 13.715, 0.0], plane_point: [-12.0, 17.065, 0.0], plane_normal: [0, -1, 0], height: 3.3, force_curve: *pneumatic, friction: 0.3, damping: 5.0e4}
  - {type: fender, name: fender4, body: barge, point: [-36.0, 13.715, 0.0], plane_point: [-36.0, 17.065, 0.0], plane_normal: [0, -1, 0], height: 3.3, force_curve: *pneumatic, friction: 0.3, damping: 5.0e4}
waves: {type: jonswap, hs: 0.6, tp: 8.0, direction: 0.0, seed: 3}   # mild swell along the quay
simulation: {duration: 600.0, output_interval: 0.5, ramp_duration: 30.0, start_from: equilibrium}
