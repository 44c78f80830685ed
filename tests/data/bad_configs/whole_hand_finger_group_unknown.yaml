# expect: task.fingers[1].group: unknown joint group 'finger9' in
# expect: puma560_salisbury.yaml (groups: arm, finger1, finger2, hand, thumb)
name: whole_hand_case1
robot: ../../../configs/robots/puma560_salisbury.yaml
initial_q: [0.1, 0.6, -2.4, 0.1, 0.6, 0.2, 0.2, 0.4, 0.8, -0.2, 0.4, 0.8, 0.0, 0.5, 0.9]
task:
  type: whole_hand
  hand_frame: palm
  fingers:
    - {group: finger1, frame: f1_tip}
    - {group: finger9, frame: f2_tip}
    - {group: thumb, frame: thumb_tip}
trajectory:
  start_time: 0.2
  duration: 1.0
  displacement: [0.0028868, -0.0028868, 0.0028868]  # m: 5 mm along (1, -1, 1)/sqrt(3)
  rotation: [0.0141421, 0.0141421, 0.0]             # rad: 0.02 about (1, 1, 0)/sqrt(2)
controller:
  scheme: hand_arm
  period: 0.005
  arm_group: arm
  hand_group: hand
  gain: adaptive
  feed_forward: true
  schedule:
    behaviour: hand_only
plant:
  dt: 0.001
run:
  duration: 5.0
