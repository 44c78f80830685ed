# expect: environment plane 'wall' intersects fingertip 'tip' at the start pose (initial_q), 2.58127 mm deep
name: planar
robot: ../../../configs/robots/planar4.yaml
initial_q: [0.785398163, -1.570796327, 1.047197551, 1.047197551]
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
plant:
  type: kinematic
  gravity: [0, 0, 0]
  environment:
    planes:
      - {name: wall, normal: [-1, 0, 0], offset: -0.832}
  sensors:
    - link: tip
run:
  duration: 1.0
