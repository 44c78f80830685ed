# expect: controller.gain_directions: 0 is out of range [1, 64]
name: planar
robot: ../../../configs/robots/planar4.yaml
initial_q: [0.7854, -1.5708, 1.0472, 1.0472]
task:
  type: position
  frame: tip
trajectory:
  start_time: 0.0
  duration: 1.0
  displacement: [0.0, 0.3, 0.0]
controller:
  scheme: hand_arm
  period: 0.005
  arm_group: arm
  hand_group: finger
  gain: matrix
  gain_directions: 0
plant:
  dt: 0.001
  gravity: [0, 0, 0]
  sensors:
    - link: tip
run:
  duration: 1.0
