# A stack of tasks on a real arm and hand (ours; docs/beyond.md): configs/real/ur5_allegro_index_line.yaml's
# line of the Allegro index fingertip (priority 1, the memo's scheme) with the palm's orientation held (priority 2)
# and the index finger's posture held (priority 3). The UR5's six joints and the finger's four leave the line
# seven directions: the palm keeps its orientation and the arm, not the finger, carries the fingertip.
name: stack_ur5_allegro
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
  stack:
    - kind: orientation                 # the palm keeps its orientation
      frame: allegro_palm_link
      priority: 2
    - kind: posture                     # and the index its posture, where the tasks above leave room
      group: index
      priority: 3
plant:
  dt: 0.001
  gravity: [0, 0, -9.81]
  sensors:
    - link: allegro_link_3.0_tip
run:
  clock: lockstep
  duration: 4.0
