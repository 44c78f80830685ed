# Memo section 7's matrix gain on Figs. 11-13's task with the Puma + finger (puma_finger_threshold.yaml): with
# eq. 11's scalar lambda_n the finger's commands zig-zag there (steepest descent across the error, routed through
# J_F+ of eq. 15; docs/figures.md); Lambda_n's conjugate directions do not (docs/beyond.md). Everything else as in
# puma_finger_threshold.yaml.
name: matrix_gain_puma_finger_threshold
robot: ../robots/puma560_finger.yaml
# Puma at its nominal pose qn (joint 3 at -pi, inside its -225..45 deg range), the finger half bent.
initial_q: [0, 0.7854, -3.1416, 0, 0.7854, 0, 0, 0.6, 0.9]
task:
  type: position
  frame: f1_tip
trajectory:
  start_time: 0.2
  duration: 4.0
  displacement: [-0.12, 0.0, 0.0]  # m, in the base frame
controller:
  scheme: hand_arm
  period: 0.005                    # s, the memo's sampling period T
  arm_group: arm
  hand_group: finger
  gain: matrix                     # memo section 7: lambda as a matrix (docs/beyond.md)
  gain_directions: 3               # eq. 11's optimal step over 3 conjugate directions
  feed_forward: false              # eq. 8 belongs to a scalar gain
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
