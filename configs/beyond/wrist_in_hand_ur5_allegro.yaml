# Memo section 7's wrist in the hand on an arm and a hand from two vendors (real/robots/ur5_allegro.yaml): the
# UR5's shoulder and elbow position the hand, which is the UR5's wrist and the Allegro index finger (7 joints);
# a small motion of the fingertip's pose, 2 cm down and a 0.15 rad turn. Otherwise as
# real/ur5_allegro_index_line.yaml. tools/beyond_figures.sh runs it beside the memo's split (arm = the UR5,
# hand = the index, eq. 11).
name: wrist_in_hand_ur5_allegro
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
  type: pose
  frame: allegro_link_3.0_tip
trajectory:
  start_time: 0.2
  duration: 3.0
  displacement: [0.0, 0.0, -0.02]       # m, in the UR5's base frame
  rotation: [0.15, 0.0, 0.0]            # rad, about its x
controller:
  scheme: hand_arm
  period: 0.005
  arm_group: proximal                   # shoulder pan, shoulder lift, elbow
  hand_group: wrist_index               # the UR5's wrist and the index finger
  hand_keeps_remainder: true            # memo section 7: the arm only positions the hand
  gain: matrix                          # memo section 7's matrix gain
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
