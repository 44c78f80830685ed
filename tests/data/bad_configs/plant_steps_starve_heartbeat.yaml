# expect: plant.dt: 0.000001 s gives 1000000 ODE steps per control period of 1.000000 s, more than the 10000 a plant may take between heartbeats (5000 per second of run.heartbeat_timeout)
name: planar
robot: ../../../configs/robots/planar4.yaml
initial_q: [0.7854, -1.5708, 1.0472, 1.0472]
task:
  type: position
  frame: tip
trajectory:
  start_time: 0.0
  duration: 2.0
  displacement: [0.0, 0.3, 0.0]
controller:
  scheme: hand_arm
  period: 1.0
  arm_group: arm
  hand_group: finger
  schedule:
    behaviour: hand_first_then_arm
plant:
  dt: 0.000001
  gravity: [0, 0, 0]
  sensors:
    - link: tip
run:
  duration: 2.0
