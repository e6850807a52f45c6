# Test fixture for mimic joints on a floating base (issue 13): a free-floating trunk carrying a
# two-joint arm with a parallel gripper (the right finger mimics the left one) and a leg whose
# knee mimics its hip with a run-time multiplier and offset. 6 joints, 4 coordinates:
# n_v = 10, n_q = 11. MADE-UP VALUES, not a real robot.
name: floating_gripper
doc: >-
  Test fixture: a floating trunk with a 2-joint arm and a parallel gripper whose right finger
  mimics the left one, and a leg whose knee mimics the hip. Made-up values.
base: floating
gravity: [0, 0, -9.81]
parameters:
  m_trunk: 4.0      # [kg]
  m_arm: 1.2
  m_palm: 0.6
  m_finger: 0.08
  m_leg: 0.8
  knee_ratio: 1.6   # knee angle per hip angle
  knee_bias: -0.3   # [rad]
joints:
  - name: shoulder
    type: revolute
    parent: trunk
    origin: { xyz: [0.2, 0, 0.1] }
    axis: [0, 0, 1]
  - name: wrist
    type: revolute
    origin: { xyz: [0.4, 0, 0.05], rpy: [1.5707963267948966, 0, 0.3] }
    axis: [0, 0, 1]
  - name: finger_left
    type: prismatic
    parent: palm
    origin: { xyz: [0.06, 0.015, 0] }
    axis: [0, 1, 0]
  - name: finger_right
    type: prismatic
    parent: palm
    origin: { xyz: [0.06, -0.015, 0] }
    axis: [0, 1, 0]
    mimic: { joint: finger_left, multiplier: -1, offset: 0.002 }
  - name: hip
    type: revolute
    parent: trunk
    origin: { xyz: [-0.15, 0.05, -0.1], rpy: [0.1, 0, 0] }
    axis: [0, 1, 0]
  - name: knee
    type: revolute
    origin: { xyz: [0, 0, -0.3] }
    axis: [0, 0.6, 0.8]
    mimic: { joint: hip, multiplier: knee_ratio, offset: knee_bias }
links:
  - name: trunk
    joint: base
    mass: m_trunk
    com: [0.02, -0.01, 0.03]
    inertia: { xx: 0.05, yy: 0.12, zz: 0.13, xy: 0.003, xz: -0.002 }
  - name: upper_arm
    joint: shoulder
    mass: m_arm
    com: [0.2, 0.01, 0.02]
    inertia: { xx: 0.002, yy: 0.016, zz: 0.017, xy: 0.0003 }
  - name: palm
    joint: wrist
    mass: m_palm
    com: [0.03, 0, 0.005]
    inertia: { xx: 0.0008, yy: 0.0006, zz: 0.0009, xz: -0.0001 }
  - name: left_finger
    joint: finger_left
    mass: m_finger
    com: [0.02, 0.004, 0]
    inertia: { xx: 0.00002, yy: 0.00004, zz: 0.00005 }
  - name: right_finger
    joint: finger_right
    mass: m_finger
    com: [0.02, -0.004, 0]
    inertia: { xx: 0.00002, yy: 0.00004, zz: 0.00005 }
  - name: thigh
    joint: hip
    mass: m_leg
    com: [0, 0.01, -0.12]
    inertia: { xx: 0.006, yy: 0.006, zz: 0.001, xz: 0.0002 }
  - name: shin
    joint: knee
    mass: 0.3
    com: [0.01, 0, -0.1]
    inertia: { xx: 0.002, yy: 0.002, zz: 0.0002 }
frames:
  - { name: pinch_point, link: right_finger, origin: { xyz: [0.03, 0, 0] } }
  - { name: foot, link: shin, origin: { xyz: [0, 0, -0.3] } }
# One entry per joint, the mimic joints included (their friction acts at `a·v` of their joint).
friction:
  viscous: [0.1, 0.05, 0.2, 0.3, 0.15, 0.08]
  coulomb: [0.01, 0.02, 0.03, 0.04, 0.02, 0.01]
tasks:
  pinch: { link: right_finger, point: [0.03, 0, 0], coordinates: [x, y, z] }
  foot: { link: shin, point: [0, 0, -0.3], coordinates: [x, y, z] }
