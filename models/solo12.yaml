# Made by `iqv import-urdf --floating --name solo12 --inertials inline` from example-robot-data's
# robots/solo_description/robots/solo12.urdf (BSD-3-Clause); this comment, `generate:` and
# `tasks:` (at the end) are appended by hand, nothing above them is edited (models/MODELS.md).
name: solo12
doc: |-
  Imported from the URDF robot `solo` by `iqv import-urdf`.
  Link `base_link` is the free-floating base (`base: floating`, the link with `joint: base`): q starts with its position and unit quaternion (x, y, z, w) in the world, v with its linear and angular velocity in its own frame.
  Joint limits, calibration and safety controllers are not imported.
  Links on fixed joints are merged into the link that carries them: `FL_FOOT` into `FL_LOWER_LEG` (joint `FL_ANKLE`), `FR_FOOT` into `FR_LOWER_LEG` (joint `FR_ANKLE`), `HL_FOOT` into `HL_LOWER_LEG` (joint `HL_ANKLE`), `HR_FOOT` into `HR_LOWER_LEG` (joint `HR_ANKLE`).
  Masses, centres of mass and inertias (about the centre of mass, in link axes) are numbers, not parameters; links without `<inertial>` are massless.
gravity: [0, 0, -9.81]
base: floating
joints:
  - name: FL_HAA
    type: revolute
    parent: base_link
    origin: { xyz: [0.1946, 0.0875, 0.0], rpy: [0.0, 0.0, 0.0] }
    axis: [1.0, 0.0, 0.0]
  - name: FL_HFE
    type: revolute
    parent: FL_SHOULDER
    origin: { xyz: [0.0, 0.014, 0.0], rpy: [0.0, 0.0, 0.0] }
    axis: [0.0, 1.0, 0.0]
  - name: FL_KFE
    type: revolute
    parent: FL_UPPER_LEG
    origin: { xyz: [0.0, 0.03745, -0.16], rpy: [0.0, 0.0, 0.0] }
    axis: [0.0, 1.0, 0.0]
  - name: FR_HAA
    type: revolute
    parent: base_link
    origin: { xyz: [0.1946, -0.0875, 0.0], rpy: [0.0, 0.0, 0.0] }
    axis: [1.0, 0.0, 0.0]
  - name: FR_HFE
    type: revolute
    parent: FR_SHOULDER
    origin: { xyz: [0.0, -0.014, 0.0], rpy: [0.0, 0.0, 0.0] }
    axis: [0.0, 1.0, 0.0]
  - name: FR_KFE
    type: revolute
    parent: FR_UPPER_LEG
    origin: { xyz: [0.0, -0.03745, -0.16], rpy: [0.0, 0.0, 0.0] }
    axis: [0.0, 1.0, 0.0]
  - name: HL_HAA
    type: revolute
    parent: base_link
    origin: { xyz: [-0.1946, 0.0875, 0.0], rpy: [0.0, 0.0, 0.0] }
    axis: [1.0, 0.0, 0.0]
  - name: HL_HFE
    type: revolute
    parent: HL_SHOULDER
    origin: { xyz: [0.0, 0.014, 0.0], rpy: [0.0, 0.0, 0.0] }
    axis: [0.0, 1.0, 0.0]
  - name: HL_KFE
    type: revolute
    parent: HL_UPPER_LEG
    origin: { xyz: [0.0, 0.03745, -0.16], rpy: [0.0, 0.0, 0.0] }
    axis: [0.0, 1.0, 0.0]
  - name: HR_HAA
    type: revolute
    parent: base_link
    origin: { xyz: [-0.1946, -0.0875, 0.0], rpy: [0.0, 0.0, 0.0] }
    axis: [1.0, 0.0, 0.0]
  - name: HR_HFE
    type: revolute
    parent: HR_SHOULDER
    origin: { xyz: [0.0, -0.014, 0.0], rpy: [0.0, 0.0, 0.0] }
    axis: [0.0, 1.0, 0.0]
  - name: HR_KFE
    type: revolute
    parent: HR_UPPER_LEG
    origin: { xyz: [0.0, -0.03745, -0.16], rpy: [0.0, 0.0, 0.0] }
    axis: [0.0, 1.0, 0.0]
links:
  - name: base_link
    joint: base
    mass: 1.16115091
    com: [0.0, 0.0, 0.0]
    inertia: { xx: 0.00578574, yy: 0.01938108, zz: 0.02476124, xy: 0.0, xz: 0.0, yz: 0.0 }
  - name: FL_SHOULDER
    joint: FL_HAA
    mass: 0.14853845
    com: [-0.078707, 0.01, 0.0]
    inertia: { xx: 3.024e-5, yy: 0.00041193, zz: 0.00041107, xy: 4.671e-5, xz: 0.0, yz: 0.0 }
  - name: FL_UPPER_LEG
    joint: FL_HFE
    mass: 0.14853845
    com: [1.377e-5, 0.01935853, -0.078707]
    inertia: { xx: 0.00041107, yy: 0.00041193, zz: 3.024e-5, xy: 0.0, xz: 0.0, yz: 4.671e-5 }
  - name: FL_LOWER_LEG
    joint: FL_KFE
    # includes link `FL_FOOT` (fixed joint `FL_ANKLE`)
    mass: 0.03763607
    com: [0.0, 0.007899211229132053, -0.10224903071020168]
    inertia: { xx: 0.0001488193037682854, yy: 0.00014913921739033597, zz: 2.6900863779494345e-6, xy: 0.0, xz: 0.0, yz: 3.0991871808848403e-6 }
  - name: FR_SHOULDER
    joint: FR_HAA
    mass: 0.14853845
    com: [-0.078707, -0.01, 0.0]
    inertia: { xx: 3.024e-5, yy: 0.00041193, zz: 0.00041107, xy: -4.671e-5, xz: 0.0, yz: 0.0 }
  - name: FR_UPPER_LEG
    joint: FR_HFE
    mass: 0.14853845
    com: [-1.377e-5, -0.01935853, -0.078707]
    inertia: { xx: 0.00041107, yy: 0.00041193, zz: 3.024e-5, xy: 0.0, xz: 0.0, yz: -4.671e-5 }
  - name: FR_LOWER_LEG
    joint: FR_KFE
    # includes link `FR_FOOT` (fixed joint `FR_ANKLE`)
    mass: 0.03763607
    com: [0.0, -0.007899211229132053, -0.10224903071020168]
    inertia: { xx: 0.0001488193037682854, yy: 0.00014913921739033597, zz: 2.6900863779494345e-6, xy: 0.0, xz: 0.0, yz: -3.0991871808848403e-6 }
  - name: HL_SHOULDER
    joint: HL_HAA
    mass: 0.14853845
    com: [0.078707, 0.01, 0.0]
    inertia: { xx: 3.024e-5, yy: 0.00041193, zz: 0.00041107, xy: 4.671e-5, xz: 0.0, yz: 0.0 }
  - name: HL_UPPER_LEG
    joint: HL_HFE
    mass: 0.14853845
    com: [1.377e-5, 0.01935853, -0.078707]
    inertia: { xx: 0.00041107, yy: 0.00041193, zz: 3.024e-5, xy: 0.0, xz: 0.0, yz: 4.671e-5 }
  - name: HL_LOWER_LEG
    joint: HL_KFE
    # includes link `HL_FOOT` (fixed joint `HL_ANKLE`)
    mass: 0.03763607
    com: [0.0, 0.007899211229132053, -0.10224903071020168]
    inertia: { xx: 0.0001488193037682854, yy: 0.00014913921739033597, zz: 2.6900863779494345e-6, xy: 0.0, xz: 0.0, yz: 3.0991871808848403e-6 }
  - name: HR_SHOULDER
    joint: HR_HAA
    mass: 0.14853845
    com: [0.078707, -0.01, 0.0]
    inertia: { xx: 3.024e-5, yy: 0.00041193, zz: 0.00041107, xy: -4.671e-5, xz: 0.0, yz: 0.0 }
  - name: HR_UPPER_LEG
    joint: HR_HFE
    mass: 0.14853845
    com: [-1.377e-5, -0.01935853, -0.078707]
    inertia: { xx: 0.00041107, yy: 0.00041193, zz: 3.024e-5, xy: 0.0, xz: 0.0, yz: -4.671e-5 }
  - name: HR_LOWER_LEG
    joint: HR_KFE
    # includes link `HR_FOOT` (fixed joint `HR_ANKLE`)
    mass: 0.03763607
    com: [0.0, -0.007899211229132053, -0.10224903071020168]
    inertia: { xx: 0.0001488193037682854, yy: 0.00014913921739033597, zz: 2.6900863779494345e-6, xy: 0.0, xz: 0.0, yz: -3.0991871808848403e-6 }
frames:
  - name: FL_FOOT
    link: FL_LOWER_LEG
    origin: { xyz: [0.0, 0.008, -0.16], rpy: [0.0, 0.0, 0.0] }
  - name: FR_FOOT
    link: FR_LOWER_LEG
    origin: { xyz: [0.0, -0.008, -0.16], rpy: [0.0, 0.0, 0.0] }
  - name: HL_FOOT
    link: HL_LOWER_LEG
    origin: { xyz: [0.0, 0.008, -0.16], rpy: [0.0, 0.0, 0.0] }
  - name: HR_FOOT
    link: HR_LOWER_LEG
    origin: { xyz: [0.0, -0.008, -0.16], rpy: [0.0, 0.0, 0.0] }
# Appended to the import: the dynamics, the forward dynamics, Ṁ, C, the link frames and the
# foot tasks; the 18×18 factorization kernels would triple the module (24 k lines).
generate: [dynamics, forward_dynamics, inverse_mass_matrix, mass_matrix_dot, coriolis_matrix, frames, tasks]
tasks:
  # The contact points (feet) for whole-body and contact control: world positions, their
  # Jacobians over v (n_v columns) and J̇ v.
  fl_foot: { link: FL_FOOT, coordinates: [x, y, z], dimension: 3 }
  fr_foot: { link: FR_FOOT, coordinates: [x, y, z], dimension: 3 }
  hl_foot: { link: HL_FOOT, coordinates: [x, y, z], dimension: 3 }
  hr_foot: { link: HR_FOOT, coordinates: [x, y, z], dimension: 3 }
  # A full pose on one foot: orientation rows are the world angular rows.
  fl_foot_pose: { link: FL_FOOT, coordinates: [x, y, z, orientation], dimension: 6 }
