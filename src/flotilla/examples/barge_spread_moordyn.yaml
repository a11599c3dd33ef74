# A flat-deck barge (91.44 m x 27.43 m, draft 5.5 m) spread-moored in 30 m of sea water by four
# dynamic chains computed by MoorDyn v2, described in the case file (issue 4 example; Flotilla
# writes the MoorDyn input). No turret: the chains run from the four deck corners at 45 deg.
# Hydrodynamics: data/barge.nc (Capytaine; regenerate with scripts/make_example_databases.py barge).
name: barge_spread_moordyn
description: "Barge spread-moored by four 300 m MoorDyn chains (76 mm studless) in 30 m water, JONSWAP Hs 2 m Tp 8 s"
environment: {water_depth: 30.0, water_density: 1025.0, gravity: 9.81}
hydrodynamics:
  database: data/barge.nc
bodies:
  - name: barge
    mass: 14.14e6                        # rho V = 1025 x 91.44 x 27.43 x 5.5
    center_of_gravity: [0.0, 0.0, 0.5]   # KG 6.0 m
    radii_of_gyration: [9.6, 22.9, 23.8] # 0.35 B, 0.25 L, 0.26 L
    geometry: {box: {length: 91.44, beam: 27.43, draft: 5.5}}
    additional_damping:
      linear: [0.0, 0.0, 0.0, 1.35e8, 0.0, 0.0]   # roll: about 5 % of critical (2.7e9 N m s; viscous, not in the BEM)
moordyn:
  line_types:   # 76 mm studless chain: 124.2 kg/m in air on a 0.1432 m volume-equivalent diameter
    - {name: chain, diameter: 0.1432, mass_per_length: 124.2, ea: 6.0e8, damping: -0.8, can: 1.0, cat: 0.5, cdn: 2.4, cdt: 1.15}
  lines:        # fairleads at the deck corners 2 m below the water line; anchors 290 m out at 45 deg
    - {name: chain1, type: chain, body: barge, fairlead: [45.72, 13.715, -2.0], anchor: [250.78, 218.77, -30.0], length: 300.0, segments: 20}
    - {name: chain2, type: chain, body: barge, fairlead: [-45.72, 13.715, -2.0], anchor: [-250.78, 218.77, -30.0], length: 300.0, segments: 20}
    - {name: chain3, type: chain, body: barge, fairlead: [-45.72, -13.715, -2.0], anchor: [-250.78, -218.77, -30.0], length: 300.0, segments: 20}
    - {name: chain4, type: chain, body: barge, fairlead: [45.72, -13.715, -2.0], anchor: [250.78, -218.77, -30.0], length: 300.0, segments: 20}
  options: {dtM: 0.002}
  coupling_interval: 0.1
  settle_time: 60.0     # MoorDyn's static solve does not converge for these grounded chains: let them settle
waves: {type: jonswap, hs: 2.0, tp: 8.0, gamma: 3.3, direction: 210.0, seed: 7}
simulation: {duration: 300.0, output_interval: 0.5, ramp_duration: 30.0, integrator: rkv65, rtol: 1.0e-6, atol: 1.0e-8}
