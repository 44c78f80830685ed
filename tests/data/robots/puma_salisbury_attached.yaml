# The memo's 15-DOF system composed from two URDFs: the Salisbury hand mounted on the Puma's flange as
# puma560_salisbury.urdf mounts it (tests/test_compose.cpp checks that the two are the same robot).
urdf: ../../../configs/robots/puma560.urdf
attach:
  - urdf: ../../../configs/robots/salisbury_hand.urdf
    to: flange
    xyz: [0, 0, 0.1]
groups:
  arm: {from: base_link, to: flange}
  finger1: {from: palm, to: f1_tip}
