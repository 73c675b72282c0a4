# Circular aluminium beam of the thesis, chapter 5 (Figure 5.1): d = 72.5 mm, L = 0.91 m,
# aluminium 7075, five measuring stations with two strain-gauge rosettes and one
# fibre Bragg grating each; 5 + 5 bending modes, a static twist shape + 2 torsion modes.
# Every key is described in docs/config.md.
beam:
  length: 0.91          # m
  twist: 0.0            # rad (untwisted)

section:
  type: circle
  diameter: 0.0725      # m

material:               # aluminium 7075 (used by simulate)
  E: 71.7e9             # Pa
  G: 26.9e9             # Pa

stations: [0.045, 0.090, 0.135, 0.270, 0.540]   # m from the clamped root

sensors:                # the same three sensors at every station
  - {id: sg1, kind: rosette, angle_deg: 90}     # from +eta toward +zeta
  - {id: sg2, kind: rosette, angle_deg: 210}
  - {id: fo1, kind: fbg, angle_deg: 330}

modes:
  chordwise: {source: analytic, count: 5}
  flapwise: {source: analytic, count: 5}
  torsion: {source: analytic, count: 2, static: 1}  # tip-torque shape + 2 modes (docs/config.md)

options:
  # The thesis's kinematics, consistent with the linear beam theory of chapter 5's analytical
  # cases (simulate). The library's default is exact; use it for FE or measured data: on
  # this beam's FE large load case it halves the error (docs/fe-truth.md).
  kinematics: small_slope
  output_points: [0.91]  # also report the tip
