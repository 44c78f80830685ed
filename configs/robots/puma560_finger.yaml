# Puma 560 + one finger of the Salisbury hand: the 9 joints of the memo's experiment (section 6).
urdf: puma560_finger.urdf
groups:
  arm: {from: base_link, to: flange}
  finger: {from: palm, to: f1_tip}
  # Memo section 7, the wrist as part of the hand: joints 1-3 position the hand, which is the wrist (joints
  # 4-6) and the finger (configs/beyond/wrist_in_hand_*.yaml).
  proximal: {from: base_link, to: link3}
  wrist_finger: {from: link3, to: f1_tip}
