# The memo's Fig. 7 (section 5): the task of Fig. 6 (planar_line.yaml, which gives Fig. 8) solved with
# the basic Jacobian transpose of Fig. 1: every joint takes part from the start (behaviour free: alpha1 =
# alpha2 = alpha3 = 0, no projector, no restoring term). Everything else as in planar_line.yaml.
name: memo_fig7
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
  schedule:
    behaviour: free
plant:
  dt: 0.001
  gravity: [0, 0, 0]
  sensors:
    - link: tip
run:
  clock: lockstep
  duration: 6.0
