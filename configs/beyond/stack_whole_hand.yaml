# A stack of tasks below the memo's (ours; docs/beyond.md): the Puma 560 with the Salisbury hand holds an
# object with three fingertips (the whole-hand task of section 4.6, priority 1: its pose and the fingertips'
# distances, eq. 23) and carries it 3 cm and turns it by 0.15 rad, while the palm is to keep its orientation
# (priority 2) and its position (priority 3). The fingers turn the object within the grasp, so that the palm
# keeps its orientation; they cannot carry it 3 cm: the palm's position gives way, and figure.csv's
# stack2_position_palm_error_mm reports what the stack could not give, while stack1_orientation_palm_error_rad
# stays near 0. bench/task_stack_peers.py runs the same stack with pink.
name: stack_whole_hand
robot: ../robots/puma560_salisbury.yaml
initial_q: [0.1, 0.6, -2.4, 0.1, 0.6, 0.2, 0.2, 0.4, 0.8, -0.2, 0.4, 0.8, 0.0, 0.5, 0.9]   # as whole_hand_case1.yaml
task:
  type: whole_hand
  hand_frame: palm
  fingers:
    - {group: finger1, frame: f1_tip}
    - {group: finger2, frame: f2_tip}
    - {group: thumb, frame: thumb_tip}
trajectory:
  start_time: 0.2
  duration: 2.0
  displacement: [0.0, 0.03, 0.0]   # m, in the base frame
  rotation: [0.15, 0.0, 0.0]       # rad, about the base's x
controller:
  scheme: hand_arm
  period: 0.005
  arm_group: arm
  hand_group: hand
  gain: matrix                     # memo section 7's matrix gain: the pose task's units mixed
  feed_forward: false
  schedule:
    behaviour: free                # the plain Jacobian transpose over all 15 joints (Fig. 1)
  stack:
    - kind: orientation
      frame: palm
      priority: 2
      gain: 10.0                   # 1/s
    - kind: position
      frame: palm
      priority: 3
      gain: 10.0
plant:
  dt: 0.001
run:
  duration: 3.0
