# Test fixture for mimic joints (issue 13, increment 5): a two-joint arm carrying a parallel
# gripper. The right finger mimics the left one (`multiplier: -1`, the fingers close together),
# a revolute finger tip mimics the wrist with a run-time multiplier, and the other tip mimics that
# tip (a chain, resolved to the wrist). 6 joints, 3 coordinates. MADE-UP VALUES, not a real robot.
name: gripper
doc: >-
  Test fixture: a 2-joint arm with a parallel gripper whose right finger mimics the left one and
  whose finger tips mimic the wrist (one directly, one through the other tip). Made-up values.
gravity: [0, 0, -9.81]
parameters:
  m_arm: 1.2       # [kg]
  m_palm: 0.6
  m_finger: 0.08
  m_tip: 0.03
  tip_ratio: 0.5   # finger-tip angle per wrist angle
  tip_bias: 0.1    # [rad]
joints:
  - name: shoulder
    type: revolute
    parent: base
    origin: { xyz: [0, 0, 0.3] }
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
  - name: tip_left
    type: revolute
    parent: left_finger
    origin: { xyz: [0.04, 0, 0], rpy: [0, 0.2, 0] }
    axis: [0, 0, 1]
    mimic: { joint: wrist, multiplier: tip_ratio, offset: tip_bias }
  - name: tip_right
    type: revolute
    parent: right_finger
    origin: { xyz: [0.04, 0, 0] }
    axis: [0, 0.6, 0.8]
    mimic: { joint: tip_left, multiplier: -1.5 }
links:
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
  - name: left_tip
    joint: tip_left
    mass: m_tip
    com: [0.01, 0, 0.002]
    inertia: { xx: 0.000004, yy: 0.000005, zz: 0.000006 }
  - name: right_tip
    joint: tip_right
    mass: m_tip
    com: [0.012, 0.001, 0]
    inertia: { xx: 0.000004, yy: 0.000005, zz: 0.000006, yz: 0.000001 }
# One entry per joint, the mimic joints included (their friction acts at `a·q̇` of their joint).
friction:
  viscous: [0.1, 0.05, 0.2, 0.3, 0.02, 0.01]
  coulomb: [0.01, 0.02, 0.03, 0.04, 0.005, 0.006]
tasks:
  pinch:
    link: right_tip
    point: [0.02, 0, 0]
    coordinates: [x, y, z, tip_right]
