# Unimation PUMA 560, standard DH, rigid-body parameters as in Peter Corke's Robotics Toolbox
# model `mdl_puma560` (petercorke/robotics-toolbox-matlab, models/mdl_puma560.m; identical numbers
# in petercorke/robotics-toolbox-python, roboticstoolbox/models/DH/Puma560.py), whose inertial
# data derive from Armstrong, Khatib & Burdick, "The Explicit Dynamic Model and Inertial
# Parameters of the PUMA 560 Arm", ICRA 1986, via Corke & Armstrong-Helouvry, "A search for
# consensus among model parameters reported for the PUMA 560 robot", ICRA 1994 (Corke's
# "params of 8/95").
#
# Kinematics (Corke, standard DH):  d = [0, 0, 0.15005, 0.4318, 0, 0] m,
#   a = [0, 0.4318, 0.0203, 0, 0, 0] m, alpha = [pi/2, 0, -pi/2, pi/2, -pi/2, 0], theta offsets 0.
#   (The MATLAB model has d1 = 0; the Python model uses d1 = 0.672 m, mounting surface to shoulder.)
# Dynamics (Corke): masses [0, 17.4, 4.8, 0.82, 0.34, 0.09] kg; COM r in link frame {i}:
#   [0 0 0], [-0.3638 0.006 0.2275], [-0.0203 -0.0141 0.070], [0 0.019 0], [0 0 0], [0 0 0.032] m;
#   inertia about the COM (Ixx Iyy Izz; all products published as 0):
#   [0 0.35 0], [0.13 0.524 0.539], [0.066 0.086 0.0125], [1.8e-3 1.3e-3 1.8e-3],
#   [0.3e-3 0.4e-3 0.3e-3], [0.15e-3 0.15e-3 0.04e-3] kg m^2.
#
# Deviations / notes:
#  * Link 1: the published tensor [0, 0.35, 0] is not a physical body. Link 1 has zero mass and only
#    rotates about y1 (= the vertical joint-1 axis, alpha1 = pi/2), so only Iyy1 enters the
#    dynamics; Ixx1 = Izz1 = 0.175 (= Iyy1/2, a flat disc) makes it physical without changing M, C, G.
#    m1 = 0 as in Corke: Armstrong found no value, and it does not appear in tau1 once the inertia is
#    referred to the link frame.
#  * Link 3: the published moments violate the triangle inequality (0.066 + 0.0125 < 0.086). They
#    are kept as published; `checks: { triangle_inequality: warn }` turns the error into a warning.
generate: [all, regressor]   # the default groups plus the opt-in regressor (issue 12)
#  * Not included: motor armature inertia (Corke's Jm, G) and friction (Corke's B and Tc are
#    motor-side and asymmetric); joint-side equivalents are listed in MODELS.md.
#  * Products of inertia are published as zero and omitted (they default to 0).
name: puma560
doc: >-
  Unimation PUMA 560, 6-DOF, standard DH, kinematic and rigid-body parameters as in Corke's
  Robotics Toolbox model mdl_puma560 (Armstrong, Khatib & Burdick 1986 data as revised in
  Corke & Armstrong-Helouvry 1994): d = (0, 0, 0.15005, 0.4318, 0, 0) m, a = (0, 0.4318, 0.0203,
  0, 0, 0) m, alpha = (pi/2, 0, -pi/2, pi/2, -pi/2, 0); masses (0, 17.4, 4.8, 0.82, 0.34, 0.09) kg,
  link-frame COMs and principal COM inertias as published (products zero). Deviations: link 1's
  published inertia (0, 0.35, 0) is not physical; since the massless link 1 only rotates about
  its y1 axis (the vertical joint-1 axis) only Iyy1 = 0.35 matters, and Ixx1 = Izz1 = 0.175 is used,
  which leaves the dynamics unchanged. Link 3's published moments (0.066, 0.086, 0.0125) violate
  the triangle inequality; they are kept and the check is downgraded to a warning. Motor armature
  inertia and (motor-side, asymmetric) friction from Corke's model are not included. Gravity
  -9.81 along base z.
checks: { triangle_inequality: warn }   # published link-3 moments violate it (see above)
parameters:
  # DH lengths [m]
  d1: 0.0
  a2: 0.4318
  d3: 0.15005
  a3: 0.0203
  d4: 0.4318
  # masses [kg]
  m1: 0.0
  m2: 17.4
  m3: 4.8
  m4: 0.82
  m5: 0.34
  m6: 0.09
  # centres of mass in link frame {i} [m]
  c1x: 0.0
  c1y: 0.0
  c1z: 0.0
  c2x: -0.3638
  c2y: 0.006
  c2z: 0.2275
  c3x: -0.0203
  c3y: -0.0141
  c3z: 0.070
  c4x: 0.0
  c4y: 0.019
  c4z: 0.0
  c5x: 0.0
  c5y: 0.0
  c5z: 0.0
  c6x: 0.0
  c6y: 0.0
  c6z: 0.032
  # inertia about the COM, link-frame axes [kg m^2]
  i1xx: 0.175      # published 0; see header (dynamically inert)
  i1yy: 0.35
  i1zz: 0.175      # published 0; see header (dynamically inert)
  i2xx: 0.13
  i2yy: 0.524
  i2zz: 0.539
  i3xx: 0.066
  i3yy: 0.086
  i3zz: 0.0125
  i4xx: 1.8e-3
  i4yy: 1.3e-3
  i4zz: 1.8e-3
  i5xx: 0.3e-3
  i5yy: 0.4e-3
  i5zz: 0.3e-3
  i6xx: 0.15e-3
  i6yy: 0.15e-3
  i6zz: 0.04e-3
joints:
  - name: q1
    type: revolute
    parent: base
    dh: { a: 0, alpha: pi/2, d: d1, theta: 0 }
  - name: q2
    type: revolute
    dh: { a: a2, alpha: 0, d: 0, theta: 0 }
  - name: q3
    type: revolute
    dh: { a: a3, alpha: -pi/2, d: d3, theta: 0 }
  - name: q4
    type: revolute
    dh: { a: 0, alpha: pi/2, d: d4, theta: 0 }
  - name: q5
    type: revolute
    dh: { a: 0, alpha: -pi/2, d: 0, theta: 0 }
  - name: q6
    type: revolute
    dh: { a: 0, alpha: 0, d: 0, theta: 0 }
links:
  - { name: link1, joint: q1, mass: m1, com: [c1x, c1y, c1z], inertia: { xx: i1xx, yy: i1yy, zz: i1zz } }
  - { name: link2, joint: q2, mass: m2, com: [c2x, c2y, c2z], inertia: { xx: i2xx, yy: i2yy, zz: i2zz } }
  - { name: link3, joint: q3, mass: m3, com: [c3x, c3y, c3z], inertia: { xx: i3xx, yy: i3yy, zz: i3zz } }
  - { name: link4, joint: q4, mass: m4, com: [c4x, c4y, c4z], inertia: { xx: i4xx, yy: i4yy, zz: i4zz } }
  - { name: link5, joint: q5, mass: m5, com: [c5x, c5y, c5z], inertia: { xx: i5xx, yy: i5yy, zz: i5zz } }
  - { name: link6, joint: q6, mass: m6, com: [c6x, c6y, c6z], inertia: { xx: i6xx, yy: i6yy, zz: i6zz } }
tasks:
  # Flange pose: position of the link-6 frame origin and its orientation (compared on SO(3));
  # a square 6-D task for operational-space control.
  flange:
    link: link6
    coordinates: [x, y, z, orientation]
    dimension: 6
