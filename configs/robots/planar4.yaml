# The memo's planar 4-DOF (Fig. 5): a 2-link arm carrying a 2-link finger.
urdf: planar4.urdf
groups:
  arm: [joint1, joint2]
  finger: [joint3, joint4]
