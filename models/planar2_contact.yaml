# Planar two-link arm with point masses at the link tips, moving in a horizontal plane: the
# test case of Šabanović & Uzunović's contact experiment (their ref. [23], whose parameters the
# seed does not give). LABELLED TEST CASE [R], from mechanisms.md §8: l1 = l2 = 0.5 m, 1 kg
# point masses at the link tips, no gravity in the plane of motion.
#
# Frames: standard DH, both joints about z; the DH frame of each link sits at its tip, where
# the point mass is. q = 0 is the arm stretched along +x.
name: planar2_contact
doc: >-
  Planar 2-link arm, point masses m1 = m2 = 1 kg at the tips of links of l1 = l2 = 0.5 m,
  joints about the vertical z axis (gravity does no work): the labelled test case of the
  observer-based contact experiment (mechanisms.md §8, reconstructed values). Task `tip`: the
  base-frame x, y of the second link's tip.
parameters:
  l1: 0.5   # link lengths [m] [R]
  l2: 0.5
  m1: 1.0   # point masses at the link tips [kg] [R]
  m2: 1.0
joints:
  - { name: q1, type: revolute, parent: base, dh: { a: l1, alpha: 0, d: 0, theta: 0 } }
  - { name: q2, type: revolute, dh: { a: l2, alpha: 0, d: 0, theta: 0 } }
links:
  - { name: link1, joint: q1, mass: m1 }
  - { name: link2, joint: q2, mass: m2 }
tasks:
  tip:
    link: link2
    coordinates: [x, y]
