# Two barges side by side next to a fixed quay caisson (issue 3 example). All three take part in
# one Capytaine run (computed on the first run, then cached: a few minutes), so the caisson's
# reflection and shielding and the barge-barge interaction are in the coefficients; the caisson
# has no degrees of freedom (fixed: true welds it to the earth). Barge 1 lies against two
# pneumatic fenders on the caisson face and barge 2 against two fenders on barge 1 (fenders between
# moving bodies); polyester hawsers (tension only, pretensioned) tie barge 1 to bollards on the
# caisson and barge 2 to barge 1. The run starts from the static equilibrium of lines and fenders.
# Beam seas from the open side. Roll gets 5 % of critical linear damping (viscous, assumed).
name: side_by_side_quay
description: "Two 60 x 20 x 5 m barges side by side beside a fixed 80 x 20 x 15 m quay caisson (BEM on first run), fenders and hawsers, beam seas"
environment: {water_depth: 30.0, water_density: 1025.0, gravity: 9.81}
hydrodynamics:
  bem:
    frequencies: {start: 0.2, stop: 2.0, count: 19}
    directions: [270.0]              # waves travel towards the quay (-y)
    panel_size: 2.5
  interaction: true
bodies:
  - name: caisson
    fixed: true
    mass: 2.46e7                           # rho V of the 80 x 20 x 15 m immersed block
    center_of_gravity: [0.0, 0.0, -7.5]
    radii_of_gyration: [7.0, 23.0, 24.0]
    geometry: {box: {length: 80.0, beam: 20.0, draft: 15.0}}
  - name: barge1
    mass: 6.15e6                           # rho V: 60 x 20 x 5 m
    center_of_gravity: [0.0, 25.0, 0.5]    # side at y = 15: 5 m gap to the caisson face at y = 10
    radii_of_gyration: [7.0, 17.5, 18.0]
    additional_damping: {linear: [0.0, 0.0, 0.0, 3.0e7, 0.0, 0.0]}   # roll: 5 % of critical (6e8 N m s)
    geometry: {box: {length: 60.0, beam: 20.0, draft: 5.0}}
  - name: barge2
    mass: 6.15e6
    center_of_gravity: [0.0, 50.0, 0.5]    # sides at y = 40 and 60: 5 m gap between the barges
    radii_of_gyration: [7.0, 17.5, 18.0]
    additional_damping: {linear: [0.0, 0.0, 0.0, 3.0e7, 0.0, 0.0]}   # roll: 5 % of critical (6e8 N m s)
    geometry: {box: {length: 60.0, beam: 20.0, draft: 5.0}}
connections:
  # polyester, T = 2.0e5 e + 2.0e4 e^2 + 1.0e3 e^3 [N] with e the strain in % (as barge_quay), 200 kN pretension
  - {type: hawser, name: quay_fore,   body: barge1, point: [25.0, 15.0, 2.0],  to_body: caisson, to_point: [40.0, 6.0, 2.0],  tension_curve: &polyester {polynomial: [2.0e5, 2.0e4, 1.0e3], of: strain_percent, valid_to: 15.0}, pretension: 2.0e5, damping: 2.0e4}
  - {type: hawser, name: quay_aft,    body: barge1, point: [-25.0, 15.0, 2.0], to_body: caisson, to_point: [-40.0, 6.0, 2.0], tension_curve: *polyester, pretension: 2.0e5, damping: 2.0e4}
  - {type: hawser, name: breast_fore, body: barge2, point: [25.0, 40.0, 2.0],  to_body: barge1, to_point: [15.0, 31.0, 2.0], tension_curve: *polyester, pretension: 2.0e5, damping: 2.0e4}
  - {type: hawser, name: breast_aft,  body: barge2, point: [-25.0, 40.0, 2.0], to_body: barge1, to_point: [-15.0, 31.0, 2.0], tension_curve: *polyester, pretension: 2.0e5, damping: 2.0e4}
  # pneumatic fenders 5 m long in the 5 m gaps (reaction in % of that length), friction 0.3
  - {type: fender, name: quay_fender_fore,  body: barge1, point: [15.0, 15.0, 0.0],  plane_body: caisson, plane_point: [15.0, 10.0, 0.0],  plane_normal: [0, 1, 0], height: 5.0, force_curve: &pneumatic {deflection_percent: [0, 5, 10, 20, 30, 40, 50, 60, 65, 70], force: [0, 1.24e5, 3.41e5, 8.37e5, 1.33e6, 1.83e6, 2.36e6, 3.10e6, 3.66e6, 4.53e6]}, friction: 0.3, damping: 5.0e4}
  - {type: fender, name: quay_fender_aft,   body: barge1, point: [-15.0, 15.0, 0.0], plane_body: caisson, plane_point: [-15.0, 10.0, 0.0], plane_normal: [0, 1, 0], height: 5.0, force_curve: *pneumatic, friction: 0.3, damping: 5.0e4}
  - {type: fender, name: barge_fender_fore, body: barge2, point: [15.0, 40.0, 0.0],  plane_body: barge1, plane_point: [15.0, 35.0, 0.0],  plane_normal: [0, 1, 0], height: 5.0, force_curve: *pneumatic, friction: 0.3, damping: 5.0e4}
  - {type: fender, name: barge_fender_aft,  body: barge2, point: [-15.0, 40.0, 0.0], plane_body: barge1, plane_point: [-15.0, 35.0, 0.0], plane_normal: [0, 1, 0], height: 5.0, force_curve: *pneumatic, friction: 0.3, damping: 5.0e4}
waves: {type: regular, amplitude: 0.5, period: 8.0, direction: 270.0}
simulation: {duration: 600.0, output_interval: 0.5, ramp_duration: 60.0, start_from: equilibrium}
