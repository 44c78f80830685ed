# expect: trajectory.rotation: a position task has no orientation to turn
name: puma_finger_line
robot: ../../../configs/robots/puma560_finger.yaml
initial_q: [0, 0.7854, -3.1416, 0, 0.7854, 0, 0, 0.6, 0.9]
task:
  type: position
  frame: f1_tip
trajectory:
  start_time: 0.2
  duration: 4.0
  displacement: [0.0, 0.12, 0.0]
  rotation: [0, 0, 0.1]   # m, in the base frame
controller:
  scheme: hand_arm
  period: 0.005                    # s, the memo's sampling period T
  arm_group: arm
  hand_group: finger
  gain: adaptive                   # lambda_n of eq. 11
  feed_forward: true               # eq. 8
  restoring_gain: 2.0              # K of eq. 19, 1/s
  schedule:
    behaviour: hand_first_then_arm
    threshold_fraction: 0.9
    max_error: 0.002               # ||e||_max of eq. 20, m
    latch: true
plant:
  dt: 0.001
  gravity: [0, 0, -9.81]
  sensors:
    - link: f1_tip
run:
  clock: lockstep
  duration: 5.0
