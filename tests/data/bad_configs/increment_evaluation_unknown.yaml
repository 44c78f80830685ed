# expect: controller.increment_evaluation: 'sometimes' is not one of
name: finger_fig3
robot: ../../../configs/robots/shadow_index_unlimited.urdf
initial_q: [-3, 0, 0, 0]
task:
  type: position
  frame: fftip
trajectory:
  start_time: 0.0
  duration: 0.0                                 # a step: the goal from the first tick
  displacement: [0.180189992452, -0.022008526888, 0.0]   # m, goal - start
controller:
  scheme: solver
  solver: msdls
  max_step: 0.001                           # Dx_max, m
  increment_evaluation: sometimes
  # One iteration per tick: at 10 ms a 1 mm step turns the knuckle at about 1 rad/s, within the
  # finger's 2 rad/s velocity limit, so the servos follow the iterations closely.
  period: 0.01
plant:
  dt: 0.001
  gravity: [0, 0, 0]
run:
  duration: 5.0
