# The memo's straight line on an arm and a hand from two vendors, composed from their URDFs
# (robots/ur5_allegro.yaml): the UR5 carries the Allegro hand's index fingertip along 10 cm. The hand-arm
# scheme moves the finger first, the arm takes over at the finger's threshold (eq. 20) and the finger is
# restored (eq. 19). The hand's other three fingers are in neither group: they are held where initial_q puts them.
name: ur5_allegro_index_line
robot: robots/ur5_allegro.yaml
initial_q:
  shoulder_lift_joint: -1.2
  elbow_joint: 1.6
  wrist_1_joint: -1.9
  wrist_2_joint: -1.5708
  allegro_joint_1.0: 0.5
  allegro_joint_2.0: 0.5
  allegro_joint_3.0: 0.5
  allegro_joint_12.0: 0.8               # the thumb across the palm (its range starts at 0.263)
task:
  type: position
  frame: allegro_link_3.0_tip
trajectory:
  start_time: 0.2
  duration: 3.0
  displacement: [0.0, 0.0, -0.10]       # m, in the UR5's base frame
controller:
  scheme: hand_arm
  period: 0.005
  arm_group: arm
  hand_group: index
  gain: adaptive                        # lambda_n of eq. 11
  feed_forward: true                    # eq. 8
  restoring_gain: 2.0                   # K of eq. 19, 1/s
  schedule:
    behaviour: hand_first_then_arm
    threshold_fraction: 0.9
    max_error: 0.002                    # ||e||_max of eq. 20, m
    latch: true
plant:
  dt: 0.001
  gravity: [0, 0, -9.81]
  sensors:
    - link: allegro_link_3.0_tip
run:
  clock: lockstep
  duration: 4.0
