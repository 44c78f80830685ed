# Memo section 7's dynamic rule on a real arm and hand (configs/real/ur5_allegro_index_line.yaml run 4x faster:
# the UR5 carries the Allegro index fingertip 10 cm in 0.75 s). With the memo's static rule the index joints'
# demand reaches their 7 rad/s; with the dynamic rule the arm takes over when a joint's demand reaches 0.8 of it.
# tools/beyond_figures.sh runs it beside the static rule (both fractions 0).
name: dynamic_rule_ur5_allegro_fast
robot: ../real/robots/ur5_allegro.yaml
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
  duration: 0.75                        # ur5_allegro_index_line.yaml's 3 s, 4x faster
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
    velocity_fraction: 0.8              # of the URDF's 7 rad/s
    acceleration_fraction: 0.8          # of effort / inertia
plant:
  dt: 0.001
  gravity: [0, 0, -9.81]
  sensors:
    - link: allegro_link_3.0_tip
run:
  clock: lockstep
  duration: 2.0
