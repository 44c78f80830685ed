# expect: run.receive_loss: 0.6 is out of range [0, 0.5]
name: planar_line
robot: ../../../configs/robots/planar4.yaml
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
  receive_loss: 0.6
  clock: lockstep
  duration: 6.0
