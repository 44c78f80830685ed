# The finger paper's Fig. 3 (Bensalah et al., section V) closed through the plant: the Shadow index finger
# of Table I from q = (-3, 0, 0, 0) rad towards a goal 181.5291 mm away, one MSDLS step
# (no Jacobian transpose phase) per tick with Dx_max = 1 mm. The goal is the
# end of the singular arc on which only q1 changes (issue 6; the paper does not print it): the fingertip
# at q = (-0.38467, 0, 0, 0), (87.131, -35.274, 0) mm. As in the paper the joints have no position
# limits (the start lies outside the knuckle's range) and there is no gravity. finger_fig2.yaml: the switched method.
# The pure iteration trace (no plant) is tools/finger_figures.sh's handarm-kin ik --trace.
name: finger_fig3
robot: robots/shadow_index_unlimited.urdf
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
  max_step: 0.001                               # Dx_max, m
  # One iteration per tick: at 10 ms a 1 mm step turns the knuckle at about 1 rad/s, within the
  # finger's 2 rad/s velocity limit, so the servos follow the iterations closely.
  period: 0.01
plant:
  dt: 0.001
  gravity: [0, 0, 0]
run:
  duration: 5.0
