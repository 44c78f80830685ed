# The memo's planar simulation (section 5, Figs. 6-8): a 2-link arm carrying a 2-link finger (Fig. 5,
# parameters of docs/models.md section 4) moves its tip along a straight line, 0.3 m in +y in 4 s, with the
# modified Jacobian transpose: joints 3 and 4 (the finger) move first; when a condition of eq. 20 fails,
# joints 1 and 2 (the arm) carry the task and the finger returns to its initial posture. The robot lies
# in a horizontal plane: no gravity acts on its joints.
name: planar_line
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
    latch: true
plant:
  dt: 0.001
  gravity: [0, 0, 0]
  sensors:
    - link: tip
run:
  clock: lockstep
  duration: 6.0
