# Puma 560 carrying the Salisbury hand: the memo's 15-DOF hand-arm system (6 arm + 3 x 3 finger joints).
urdf: puma560_salisbury.urdf
groups:
  arm: {from: base_link, to: flange}
  finger1: {from: palm, to: f1_tip}
  finger2: {from: palm, to: f2_tip}
  thumb: {from: palm, to: thumb_tip}
  hand: [f1_joint1, f1_joint2, f1_joint3, f2_joint1, f2_joint2, f2_joint3, thumb_joint1, thumb_joint2, thumb_joint3]
