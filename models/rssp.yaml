# A spatial slider-crank (RSSP linkage): crank about the base z axis, a connecting rod with ball
# joints at both ends, and a slider on a line parallel to x that lies off the crank's plane.
# Textbook-style values chosen here (not from a paper). Spatial pose-expression bodies: the rod
# is oriented by two angles (its spin about its own axis is not a coordinate, which is exact for
# a slender rod: no moment of inertia about that axis).
name: rssp
doc: >-
  Spatial slider-crank (RSSP, textbook-style values): crank r = 0.1 m about the base z axis, rod
  l = 0.35 m with ball joints, slider on the line y = e, z = h parallel to x; gravity along -y.
  Q = [psi, beta, s, theta] (rod heading and elevation, slider position, crank angle), independent
  theta; the rod's end coincides with the slider along x, y and z.
gravity: [0, -9.81, 0]
parameters:
  r: 0.1
  l: 0.35
  e: 0.05
  h: 0.08
  m1: 0.4
  m2: 0.6
  m3: 1.5
  c3: 2.0
  b1: 0.01
coordinates: [psi, beta, s, theta]
independent: [theta]
bodies:
  - name: crank
    pose: { position: [0, 0, 0], rotation: [{ z: theta }] }
    mass: m1
    com: [r/2, 0, 0]
    inertia: { xx: 1e-5, yy: m1*r^2/12, zz: m1*r^2/12 + 1e-5 }
  - name: rod
    # heading psi about z, then elevation beta (positive towards +z): u = Rz(psi) Ry(-beta) e_x
    pose: { position: [r*cos(theta), r*sin(theta), 0], rotation: [{ z: psi }, { y: -beta }] }
    mass: m2
    com: [l/2, 0, 0]
    inertia: { yy: m2*l^2/12, zz: m2*l^2/12 }
  - name: slider
    pose: { position: [s, e, h] }
    mass: m3
loops:
  - a: { body: rod, point: [l, 0, 0] }
    b: { body: slider }
forces:
  - { name: slider_damping, body: slider, force: [-c3*s_dot, 0, 0] }
  - { name: crank_bearing, body: crank, torque: [0, 0, -b1*theta_dot] }
outputs:
  slider_x: s
