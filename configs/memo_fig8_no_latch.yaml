# Fig. 8's task (planar_line.yaml) with eqs. 20-22 as written, without our latch: alpha1 follows eq. 20
# every period, so it is 1 again as soon as q3 is back inside its threshold. The finger then carries the task
# again and is pushed back out: it stays at its threshold (81 deg) instead of being restored to q0, while
# alpha1 takes values between 0 and 1 (eq. 20's exponential). Everything else as in planar_line.yaml.
name: memo_fig8_no_latch
robot: robots/planar4.yaml
initial_q: [0.785398163, -1.570796327, 1.047197551, 1.047197551]   # (45, -90, 60, 60) degrees
task:
  type: position
  frame: tip
trajectory:
  start_time: 0.0
  duration: 4.0
  displacement: [0.0, 0.3, 0.0]    # m: (0.8296, 0.1225) -> (0.8296, 0.4225)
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
    max_error: 0.005               # ||e||_max of eq. 20, m
    latch: false                   # eqs. 20-22 as written: alpha1 = 1 again as soon as eq. 20 holds
plant:
  dt: 0.001
  gravity: [0, 0, 0]
  sensors:
    - link: tip
run:
  clock: lockstep
  duration: 6.0
