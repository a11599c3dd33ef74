# Two barges side by side next to a fixed quay caisson (issue 3 example). All three take part in
# one Capytaine run (computed on the first run, then cached: a few minutes), so the caisson's
# reflection and shielding and the barge-barge interaction are in the coefficients; the caisson
# has no degrees of freedom (fixed: true welds it to the earth). The barges are tied to each other
# by two breast springs and to the caisson by two springs each. Beam seas from the open side.
name: side_by_side_quay
description: "Two 60 x 20 x 5 m barges side by side beside a fixed 80 x 20 x 15 m quay caisson (BEM on first run), beam seas"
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
    geometry: {box: {length: 60.0, beam: 20.0, draft: 5.0}}
  - name: barge2
    mass: 6.15e6
    center_of_gravity: [0.0, 50.0, 0.5]    # sides at y = 40 and 60: 5 m gap between the barges
    radii_of_gyration: [7.0, 17.5, 18.0]
    geometry: {box: {length: 60.0, beam: 20.0, draft: 5.0}}
connections:
  - {type: spring, name: quay_fore, body: barge1, point: [25.0, 15.0, 2.0], to_body: caisson, to_point: [25.0, 10.0, 2.0], stiffness: 2.0e5, pretension: 2.0e5}
  - {type: spring, name: quay_aft, body: barge1, point: [-25.0, 15.0, 2.0], to_body: caisson, to_point: [-25.0, 10.0, 2.0], stiffness: 2.0e5, pretension: 2.0e5}
  - {type: spring, name: breast_fore, body: barge2, point: [25.0, 40.0, 2.0], to_body: barge1, to_point: [25.0, 35.0, 2.0], stiffness: 2.0e5, pretension: 2.0e5}
  - {type: spring, name: breast_aft, body: barge2, point: [-25.0, 40.0, 2.0], to_body: barge1, to_point: [-25.0, 35.0, 2.0], stiffness: 2.0e5, pretension: 2.0e5}
waves: {type: regular, amplitude: 0.5, period: 8.0, direction: 270.0}
simulation: {duration: 600.0, output_interval: 0.5, ramp_duration: 60.0}
