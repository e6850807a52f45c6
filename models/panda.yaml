# Franka Emika Panda, 7-DOF, MODIFIED DH (Craig) with the identified dynamic parameters of
# C. Gaz, M. Cognetti, A. Oliva, P. Robuffo Giordano, A. De Luca, "Dynamic Identification of the
# Franka Emika Panda Robot With Retrieval of Feasible Parameters Using Penalty-Based Optimization",
# IEEE Robotics and Automation Letters 4(4), 2019, pp. 4147-4154.
#
# Numbers copied verbatim from the authors' public repository marcocognetti/FrankaEmikaPandaDynModel:
#  * kinematics: matlab/utils/Load_Franka_DH.m (Franka's published modified-DH table)
#      a = [0, 0, 0, 0.0825, -0.0825, 0, 0.088] m, d = [0.333, 0, 0.316, 0, 0.384, 0, 0] m,
#      alpha = [0, -pi/2, pi/2, pi/2, -pi/2, pi/2, pi/2], theta offsets 0
#      (the 8th, fixed flange row d = 0.107 m carries no link and is left out);
#      T_i = Rx(alpha) Tx(a) Rz(theta + q_i) Tz(d), exactly the `mdh` convention of this format;
#  * masses m, centres of mass CoM_l and inertia tensors Il: matlab/ConvertDynPars2VREP/
#    DynPars2VREP.m, "the values reported in tables VIII and IX of the Supplementary material"
#    (pdf/RA-L_2019_PandaDynIdent_SUPPLEMENTARY_MATERIAL.pdf). Il rows are
#    [Ixx, Ixy, Ixz, Iyy, Iyz, Izz] (tensor entries), the barycentric tensor with axes parallel to
#    the link frame; CoM_l is in link frame {i} (modified-DH frame i, i.e. franka_description's
#    panda_link<i>).
#  * Link 1's COM z is 0 in the paper's table: it lies along the joint-1 axis and does not enter
#    the dynamics (copies derived from franka_description use -0.04762 instead).
#  * Friction is NOT included: the identified model is a sigmoid per joint,
#      tau_f = FI1 / (1 + exp(-FI2 (dq + FI3))) - FI1 / (1 + exp(-FI2 FI3))
#    (cpp/panda_dyn_model_example/include/franka_model.h), which has no exact viscous + Coulomb
#    form. Its coefficients are listed in MODELS.md.
#  * Not included: the flange/hand, motor (reflected) inertia.
name: panda
doc: >-
  Franka Emika Panda, 7-DOF, modified (Craig) DH as published by Franka (a = 0, 0, 0, 0.0825,
  -0.0825, 0, 0.088 m; d = 0.333, 0, 0.316, 0, 0.384, 0, 0 m; alpha = 0, -pi/2, pi/2, pi/2, -pi/2,
  pi/2, pi/2), with the identified, physically feasible dynamic parameters of Gaz, Cognetti,
  Oliva, Robuffo Giordano and De Luca, IEEE RA-L 2019 (masses, centres of mass in the link frames
  and full inertia tensors about the centres of mass), copied verbatim from the authors'
  repository marcocognetti/FrankaEmikaPandaDynModel (matlab/ConvertDynPars2VREP/DynPars2VREP.m,
  tables VIII-IX of the paper's supplementary material). Nothing is reconstructed. The flange
  (d = 0.107 m), the hand and motor inertias are not included. Friction is left out: the paper
  identifies a sigmoidal friction model that has no exact viscous + Coulomb form. Gravity -9.81
  along base z.
generate: [all, regressor]   # the default groups plus the opt-in regressor (issue 12)
parameters:
  # modified DH lengths [m]
  d1: 0.333
  d3: 0.316
  a4: 0.0825
  a5: -0.0825
  d5: 0.384
  a7: 0.088
  # masses [kg]
  m1: 4.970684
  m2: 0.646926
  m3: 3.228604
  m4: 3.587895
  m5: 1.225946
  m6: 1.666555
  m7: 7.35522e-01
  # centres of mass in link frame {i} [m] (CoM_l)
  c1x: 3.875e-03
  c1y: 2.081e-03
  c1z: 0.0
  c2x: -3.141e-03
  c2y: -2.872e-02
  c2z: 3.495e-03
  c3x: 2.7518e-02
  c3y: 3.9252e-02
  c3z: -6.6502e-02
  c4x: -5.317e-02
  c4y: 1.04419e-01
  c4z: 2.7454e-02
  c5x: -1.1953e-02
  c5y: 4.1065e-02
  c5z: -3.8437e-02
  c6x: 6.0149e-02
  c6y: -1.4117e-02
  c6z: -1.0517e-02
  c7x: 1.0517e-02
  c7y: -4.252e-03
  c7z: 6.1597e-02
  # inertia tensors about the COM, link-frame axes [kg m^2] (Il: xx, xy, xz, yy, yz, zz)
  i1xx: 7.0337e-01
  i1xy: -1.3900e-04
  i1xz: 6.7720e-03
  i1yy: 7.0661e-01
  i1yz: 1.9169e-02
  i1zz: 9.1170e-03
  i2xx: 7.9620e-03
  i2xy: -3.9250e-03
  i2xz: 1.0254e-02
  i2yy: 2.8110e-02
  i2yz: 7.0400e-04
  i2zz: 2.5995e-02
  i3xx: 3.7242e-02
  i3xy: -4.7610e-03
  i3xz: -1.1396e-02
  i3yy: 3.6155e-02
  i3yz: -1.2805e-02
  i3zz: 1.0830e-02
  i4xx: 2.5853e-02
  i4xy: 7.7960e-03
  i4xz: -1.3320e-03
  i4yy: 1.9552e-02
  i4yz: 8.6410e-03
  i4zz: 2.8323e-02
  i5xx: 3.5549e-02
  i5xy: -2.1170e-03
  i5xz: -4.0370e-03
  i5yy: 2.9474e-02
  i5yz: 2.2900e-04
  i5zz: 8.6270e-03
  i6xx: 1.9640e-03
  i6xy: 1.0900e-04
  i6xz: -1.1580e-03
  i6yy: 4.3540e-03
  i6yz: 3.4100e-04
  i6zz: 5.4330e-03
  i7xx: 1.2516e-02
  i7xy: -4.2800e-04
  i7xz: -1.1960e-03
  i7yy: 1.0027e-02
  i7yz: -7.4100e-04
  i7zz: 4.8150e-03
joints:
  - name: q1
    type: revolute
    parent: base
    mdh: { a: 0, alpha: 0, d: d1, theta: 0 }
  - name: q2
    type: revolute
    mdh: { a: 0, alpha: -pi/2, d: 0, theta: 0 }
  - name: q3
    type: revolute
    mdh: { a: 0, alpha: pi/2, d: d3, theta: 0 }
  - name: q4
    type: revolute
    mdh: { a: a4, alpha: pi/2, d: 0, theta: 0 }
  - name: q5
    type: revolute
    mdh: { a: a5, alpha: -pi/2, d: d5, theta: 0 }
  - name: q6
    type: revolute
    mdh: { a: 0, alpha: pi/2, d: 0, theta: 0 }
  - name: q7
    type: revolute
    mdh: { a: a7, alpha: pi/2, d: 0, theta: 0 }
links:
  - name: link1
    joint: q1
    mass: m1
    com: [c1x, c1y, c1z]
    inertia: { xx: i1xx, yy: i1yy, zz: i1zz, xy: i1xy, xz: i1xz, yz: i1yz }
  - name: link2
    joint: q2
    mass: m2
    com: [c2x, c2y, c2z]
    inertia: { xx: i2xx, yy: i2yy, zz: i2zz, xy: i2xy, xz: i2xz, yz: i2yz }
  - name: link3
    joint: q3
    mass: m3
    com: [c3x, c3y, c3z]
    inertia: { xx: i3xx, yy: i3yy, zz: i3zz, xy: i3xy, xz: i3xz, yz: i3yz }
  - name: link4
    joint: q4
    mass: m4
    com: [c4x, c4y, c4z]
    inertia: { xx: i4xx, yy: i4yy, zz: i4zz, xy: i4xy, xz: i4xz, yz: i4yz }
  - name: link5
    joint: q5
    mass: m5
    com: [c5x, c5y, c5z]
    inertia: { xx: i5xx, yy: i5yy, zz: i5zz, xy: i5xy, xz: i5xz, yz: i5yz }
  - name: link6
    joint: q6
    mass: m6
    com: [c6x, c6y, c6z]
    inertia: { xx: i6xx, yy: i6yy, zz: i6zz, xy: i6xy, xz: i6xz, yz: i6yz }
  - name: link7
    joint: q7
    mass: m7
    com: [c7x, c7y, c7z]
    inertia: { xx: i7xx, yy: i7yy, zz: i7zz, xy: i7xy, xz: i7xz, yz: i7yz }
tasks:
  # Flange pose (link-7 frame origin and orientation, compared on SO(3)): a 6-D task for the
  # redundant 7-DOF arm.
  flange:
    link: link7
    coordinates: [x, y, z, orientation]
    dimension: 6
