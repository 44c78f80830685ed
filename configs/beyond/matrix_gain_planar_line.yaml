# Memo section 7's first proposal on Fig. 8's task (planar_line.yaml): the gain of the loop "not simply as a
# scalar, but as a full n_j x n_j matrix". Lambda_n takes eq. 11's optimal step over three conjugate directions of
# V (eq. 6) instead of one (docs/beyond.md); eq. 8's feed-forward, a scalar gain's, is off. Everything else as
# in planar_line.yaml: the finger first, the arm when eq. 20's threshold condition fails.
name: matrix_gain_planar_line
robot: ../robots/planar4.yaml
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
  gain: matrix                     # memo section 7: lambda as a matrix (docs/beyond.md)
  gain_directions: 3               # eq. 11's optimal step over 3 conjugate directions
  feed_forward: false              # eq. 8 belongs to a scalar gain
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
