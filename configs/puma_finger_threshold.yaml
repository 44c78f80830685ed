# Figs. 11-13's experiment (default.yaml) on another line: the fingertip 0.12 m along -x (towards the Puma's
# base) instead of +y. On default.yaml's line the first period ends at eq. 20's error condition, where the
# fingertip passes 0.11 mm from the finger's own abduction axis (a singularity of the finger); on this one
# it ends as in Fig. 8, when a finger joint (f1_joint2) reaches its threshold. Everything else as in
# default.yaml.
name: puma_finger_threshold
robot: robots/puma560_finger.yaml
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
  gain: adaptive                   # lambda_n of eq. 11
  feed_forward: false              # as in default.yaml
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
