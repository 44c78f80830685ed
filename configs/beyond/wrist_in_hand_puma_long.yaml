# wrist_in_hand_puma_small.yaml's split on a motion beyond the wrist and finger's reach: 15 cm and a 0.3 rad
# turn in 3 s. The hand moves alone until a joint of it reaches its threshold (eq. 20); then joints 1-3 carry
# the hand's position while the hand keeps the orientation (hand_keeps_remainder), and it is restored as far as
# the arm can compensate. tools/beyond_figures.sh runs it beside the memo's split.
name: wrist_in_hand_puma_long
robot: ../robots/puma560_finger.yaml
initial_q: [0, 0.7854, -3.1416, 0, 0.7854, 0, 0, 0.6, 0.9]   # as default.yaml
task:
  type: pose
  frame: f1_tip
trajectory:
  start_time: 0.2
  duration: 3.0
  displacement: [0.0, 0.15, 0.0]   # m, in the base frame
  rotation: [0.0, 0.0, 0.3]        # rad, about the base's z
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
  duration: 4.5
