# A barge moored at a quay (issue 4 example): the flat-deck barge of data/barge.nc (91.44 m x
# 27.43 m, draft 5.5 m, 30 m of sea water) alongside a quay, the quay a fixed vertical face at
# y = 17.065 m (no body: its reflection is not modelled). Eight polyester lines to bollards 10 m
# behind the face (two bow, two stern, two breast and two spring lines) with the cubic strain
# curve of a polyester rope (T in N, strain in % of the unstretched length), pretensioned to
# 200 kN, pull the barge onto four 3.3 m pneumatic fenders on the face; regular beam waves
# travelling towards the quay push it on and off the fenders. The results hold line_tension,
# fender_force, fender_deflection and the events (contact, separation, taut, slack, break).
name: barge_quay
description: "Barge at a quay: 8 polyester lines (nonlinear, pretensioned) and 4 pneumatic fenders, beam waves towards the quay"
environment: {water_depth: 30.0, water_density: 1025.0, gravity: 9.81}
hydrodynamics:
  database: data/barge.nc
bodies:
  - name: barge
    mass: 14.14e6                        # rho V = 1025 x 91.44 x 27.43 x 5.5
    center_of_gravity: [0.0, 0.0, 0.5]   # KG 6.0 m; deck 2.0 m above the water line (depth 7.5 m)
    radii_of_gyration: [9.6, 22.9, 23.8] # 0.35 B, 0.25 L, 0.26 L
    geometry: {box: {length: 91.44, beam: 27.43, draft: 5.5}}   # side facing the quay at y = 13.715
    additional_damping:
      linear: [0.0, 0.0, 0.0, 1.35e8, 0.0, 0.0]   # roll: about 5 % of critical (viscous, not in the BEM)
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
waves: {type: regular, amplitude: 0.5, period: 9.0, direction: 90.0}   # towards the quay (+y)
simulation: {duration: 300.0, output_interval: 0.25, ramp_duration: 30.0, integrator: rkv65, rtol: 1.0e-6, atol: 1.0e-8}
