# Universal Robots UR5 (CB3, "serie 3"), 6-DOF, standard DH.
#
# Sources:
#  * Kinematics: Universal Robots' published DH table for the UR5 (UR article "Parameters for
#    calculations of kinematics and dynamics"; CB3 user manual, "UR5 serie 3"):
#    d1 = 0.089159, a2 = -0.425, a3 = -0.39225, d4 = 0.10915, d5 = 0.09465, d6 = 0.0823 m,
#    alpha = [pi/2, 0, 0, pi/2, -pi/2, 0], theta offsets 0. Same values in ros-industrial/
#    universal_robot, ur_description/config/ur5/physical_parameters.yaml (dh_parameters).
#  * Masses: ros-industrial/universal_robot, ur_description/config/ur5/physical_parameters.yaml
#    (inertia_parameters): 3.7, 8.393, 2.275, 1.219, 1.219, 0.1879 kg. NOTE: UR's DH article, as
#    transcribed in Corke's Robotics Toolbox (models/mdl_ur5.m, roboticstoolbox/models/DH/UR5.py),
#    lists 2.33 kg for link 3 and 0.1897 kg for link 6; override m3/m6 to use those.
#  * Centres of mass: UR's DH article (as transcribed by Corke; the current UR page gives the same
#    numbers for the UR5e), in DH link frame {i}: [0, -0.02561, 0.00193], [0.2125, 0, 0.11336],
#    [0.15, 0, 0.0265], [0, -0.0018, 0.01634], [0, 0.0018, 0.01634], [0, 0, -0.001159] m.
#    Link 5's y sign follows UR's UR5e row (+0.0018); Corke's UR5 transcription has -0.0018.
#  * Inertias: APPROXIMATED. UR does not publish them for the UR5. Solid-cylinder tensors about the
#    COM with the radius r and length h of ros-industrial ur_description
#    (config/ur5/physical_parameters.yaml `links:`, used by urdf/inc/ur_macro.xacro through the
#    `cylinder_inertial` macro of urdf/inc/ur_common.xacro):
#        about the cylinder axis:        m r^2 / 2
#        about the two transverse axes:  m (3 r^2 + h^2) / 12
#    (r, h) = (0.075, 0.178), (0.06, 0.425), (0.06, 0.39225), (0.06, 0.095), (0.06, 0.085),
#    (0.0375, 0.0305) m. The wrist entries are listed twice in that YAML; the last occurrence
#    (the one a YAML loader keeps) is used. Cylinder axes as in ur_macro.xacro, transformed into
#    the DH frames (ur_description's link frames differ from DH frame {i} by a pure rotation
#    about x, or not at all):
#        shoulder (link 1): URDF z = joint-1 axis   -> DH y1
#        upper arm (link 2), forearm (link 3): URDF x (rpy 0 pi/2 0) -> DH x2, x3 (along the link)
#        wrist 1 (link 4): URDF z = joint-4 axis    -> DH y4
#        wrist 2 (link 5): URDF z = joint-5 axis    -> DH -y5
#        wrist 3 (link 6): URDF z = joint-6 axis    -> DH z6
#    The tensors are placed at UR's COMs, not at ur_description's cylinder centres.
name: ur5
doc: >-
  Universal Robots UR5 (CB3), 6-DOF, standard DH from UR's published table (d1 = 0.089159,
  a2 = -0.425, a3 = -0.39225, d4 = 0.10915, d5 = 0.09465, d6 = 0.0823 m; alpha = pi/2, 0, 0, pi/2,
  -pi/2, 0). Masses from ros-industrial ur_description (3.7, 8.393, 2.275, 1.219, 1.219, 0.1879 kg;
  UR's own table as transcribed by Corke gives 2.33 kg for link 3 and 0.1897 kg for link 6).
  Centres of mass in the DH link frames from UR's table. Inertias are APPROXIMATIONS: UR does not
  publish them, so each link is a solid cylinder (m r^2/2 about its axis, m(3r^2 + h^2)/12
  transverse) with the radius and length used by ros-industrial ur_description, its axis rotated
  from the URDF link frame into the DH frame (shoulder: y1; upper arm and forearm: x2, x3; wrists:
  y4, y5, z6), and the tensor placed at UR's centre of mass. No friction, no motor inertia.
  Gravity -9.81 along base z.
parameters:
  # DH [m]
  d1: 0.089159
  a2: -0.425
  a3: -0.39225
  d4: 0.10915
  d5: 0.09465
  d6: 0.0823
  # masses [kg] (ros-industrial ur_description)
  m1: 3.7
  m2: 8.393
  m3: 2.275
  m4: 1.219
  m5: 1.219
  m6: 0.1879
  # centres of mass in DH frame {i} [m] (UR)
  c1x: 0.0
  c1y: -0.02561
  c1z: 0.00193
  c2x: 0.2125
  c2y: 0.0
  c2z: 0.11336
  c3x: 0.15
  c3y: 0.0
  c3z: 0.0265
  c4x: 0.0
  c4y: -0.0018
  c4z: 0.01634
  c5x: 0.0
  c5y: 0.0018
  c5z: 0.01634
  c6x: 0.0
  c6y: 0.0
  c6z: -0.001159
  # inertia cylinders [m] (ros-industrial ur_description): radius r, length h
  r1: 0.075
  h1: 0.178
  r2: 0.06
  h2: 0.425
  r3: 0.06
  h3: 0.39225
  r4: 0.06
  h4: 0.095
  r5: 0.06
  h5: 0.085
  r6: 0.0375
  h6: 0.0305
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
    dh: { a: a3, alpha: 0, d: 0, theta: 0 }
  - name: q4
    type: revolute
    dh: { a: 0, alpha: pi/2, d: d4, theta: 0 }
  - name: q5
    type: revolute
    dh: { a: 0, alpha: -pi/2, d: d5, theta: 0 }
  - name: q6
    type: revolute
    dh: { a: 0, alpha: 0, d: d6, theta: 0 }
links:
  - name: shoulder          # cylinder axis along y1 (joint-1 axis)
    joint: q1
    mass: m1
    com: [c1x, c1y, c1z]
    inertia: { xx: "m1*(3*r1^2 + h1^2)/12", yy: "m1*r1^2/2", zz: "m1*(3*r1^2 + h1^2)/12" }
  - name: upper_arm         # cylinder axis along x2 (along the link)
    joint: q2
    mass: m2
    com: [c2x, c2y, c2z]
    inertia: { xx: "m2*r2^2/2", yy: "m2*(3*r2^2 + h2^2)/12", zz: "m2*(3*r2^2 + h2^2)/12" }
  - name: forearm           # cylinder axis along x3
    joint: q3
    mass: m3
    com: [c3x, c3y, c3z]
    inertia: { xx: "m3*r3^2/2", yy: "m3*(3*r3^2 + h3^2)/12", zz: "m3*(3*r3^2 + h3^2)/12" }
  - name: wrist_1           # cylinder axis along y4 (joint-4 axis)
    joint: q4
    mass: m4
    com: [c4x, c4y, c4z]
    inertia: { xx: "m4*(3*r4^2 + h4^2)/12", yy: "m4*r4^2/2", zz: "m4*(3*r4^2 + h4^2)/12" }
  - name: wrist_2           # cylinder axis along y5 (joint-5 axis)
    joint: q5
    mass: m5
    com: [c5x, c5y, c5z]
    inertia: { xx: "m5*(3*r5^2 + h5^2)/12", yy: "m5*r5^2/2", zz: "m5*(3*r5^2 + h5^2)/12" }
  - name: wrist_3           # cylinder axis along z6 (joint-6 axis)
    joint: q6
    mass: m6
    com: [c6x, c6y, c6z]
    inertia: { xx: "m6*(3*r6^2 + h6^2)/12", yy: "m6*(3*r6^2 + h6^2)/12", zz: "m6*r6^2/2" }
tasks:
  # Flange pose: position of the wrist_3 (link-6) frame origin and its orientation (the
  # rotation vector of the frame's rotation; controllers compare orientations on SO(3), so the
  # error never wraps); a square 6-D task for operational-space control.
  flange:
    link: wrist_3
    coordinates: [x, y, z, orientation]
    dimension: 6
  # The same pose with roll-pitch-yaw angles (R = Rz(yaw) Ry(pitch) Rx(roll)): roll wraps at ±π,
  # which is where it sits with the tool pointing down, and pitch = ±π/2 is singular.
  flange_rpy:
    link: wrist_3
    coordinates: [x, y, z, roll, pitch, yaw]
    dimension: 6
