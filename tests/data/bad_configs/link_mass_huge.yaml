# expect: link 'link1' has the mass 1e+300 kg
name: planar
robot: link_mass_huge.urdf
initial_q: [0.7854, -1.5708, 1.0472, 1.0472]
task:
  type: position
  frame: tip
trajectory:
  start_time: 0.0
  duration: 1.0
  displacement: [0.0, 0.3, 0.0]
controller:                     # a solver: a URDF without a description has no joint groups
  scheme: solver
  solver: dls
  period: 0.005
plant:
  dt: 0.001
  gravity: [0, 0, 0]
  sensors:
    - link: tip
run:
  duration: 1.0
