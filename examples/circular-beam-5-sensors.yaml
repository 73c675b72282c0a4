# The circular beam of examples/circular-beam.yaml with five sensors per station, as in
# thesis sec. 5.6 ("two additional sensors have been added: a strain gauge and an optical
# fibre sensor"). The thesis's Figure 5.48 does not survive in its text, so the positions
# are ours: the three original sensors stay at 90, 210 and 330 deg and the two new ones go
# diametrically opposite sg1 and fo1, so the five sit on a 60 deg grid (90, 150, 210, 270,
# 330 deg): 3 rosettes (twist from 3 shear readings) and 2 fibres (5 axial readings per
# station for the bending least squares).
beam:
  length: 0.91          # m
  twist: 0.0            # rad

section:
  type: circle
  diameter: 0.0725      # m

material:               # aluminium 7075
  E: 71.7e9             # Pa
  G: 26.9e9             # Pa

stations: [0.045, 0.090, 0.135, 0.270, 0.540]   # m

sensors:
  - {id: sg1, kind: rosette, angle_deg: 90}
  - {id: sg2, kind: rosette, angle_deg: 210}
  - {id: fo1, kind: fbg, angle_deg: 330}
  - {id: sg3, kind: rosette, angle_deg: 270}    # added: opposite sg1
  - {id: fo2, kind: fbg, angle_deg: 150}        # added: opposite fo1

modes:
  chordwise: {source: analytic, count: 5}
  flapwise: {source: analytic, count: 5}
  torsion: {source: analytic, count: 2, static: 1}  # tip-torque shape + 2 modes (docs/config.md)

options:
  # The thesis's kinematics, consistent with the linear beam theory of chapter 5's analytical
  # cases (simulate). The library's default is exact; use it for FE or measured data: on
  # this beam's FE large load case it halves the error (docs/fe-truth.md).
  kinematics: small_slope
  output_points: [0.91]
