# Puma 560 + one finger of the Salisbury hand: the 9 joints of the memo's experiment (section 6).
urdf: puma560_finger.urdf
groups:
  arm: {from: base_link, to: flange}
  finger: {from: palm, to: f1_tip}
