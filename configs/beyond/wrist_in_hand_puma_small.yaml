# Memo section 7's second proposal on the Puma + finger: "the 'arm' would have only the responsibility to
# position the 'hand' in the work-space, while all the remaining actions would be executed by the 'hand'...
# requiring no motion of the arm in manipulation tasks in which only small motions are required". The arm is
# joints 1-3 (group proximal), the hand the wrist and the finger (wrist_finger, 6 joints), and eqs. 18-19 leave
# the hand what the arm cannot do (hand_keeps_remainder). A small motion of the fingertip's pose: 2 cm and a
# 0.15 rad turn. The gain is section 7's matrix (eq. 11's scalar gain lags on a pose task: docs/beyond.md).
# tools/beyond_figures.sh runs it beside the memo's split (arm = joints 1-6, hand = the finger, eq. 11).
name: wrist_in_hand_puma_small
robot: ../robots/puma560_finger.yaml
initial_q: [0, 0.7854, -3.1416, 0, 0.7854, 0, 0, 0.6, 0.9]   # as default.yaml
task:
  type: pose
  frame: f1_tip
trajectory:
  start_time: 0.2
  duration: 2.0
  displacement: [0.0, 0.02, 0.0]   # m, in the base frame
  rotation: [0.0, 0.0, 0.15]       # rad, about the base's z
controller:
  scheme: hand_arm
  period: 0.005
  arm_group: proximal              # joints 1-3
  hand_group: wrist_finger         # joints 4-6 and the finger
  hand_keeps_remainder: true       # memo section 7: the arm only positions the hand
  gain: matrix                     # memo section 7's matrix gain
  restoring_gain: 2.0              # K of eq. 19, 1/s
  schedule:
    behaviour: hand_first_then_arm
    threshold_fraction: 0.9
    max_error: 0.002               # ||e||_max of eq. 20, m
    latch: true
plant:
  dt: 0.001
  gravity: [0, 0, -9.81]
run:
  clock: lockstep
  duration: 3.0
