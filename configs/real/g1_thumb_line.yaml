# The memo's straight line (section 6) on a robot users have: the Unitree G1's left arm (7 joints) carries
# the thumb of its Dex3 hand (3 joints) along 10 cm. The hand-arm scheme moves the thumb first; when one of
# its joints crosses its threshold (eq. 20) the arm takes over and the thumb is restored (eq. 19). The other
# 33 joints (legs, waist, right arm, the other fingers) are in neither group: they are held where initial_q
# puts them. The robot stands on its pelvis (the root link, fixed here).
name: g1_thumb_line
robot: robots/g1_dex3.yaml
# Joints not named start at 0 (clamped into their limits): the arm forward and bent, the thumb half closed.
initial_q:
  left_shoulder_pitch_joint: -0.6
  left_shoulder_roll_joint: 0.3
  left_elbow_joint: 0.9
  left_wrist_roll_joint: 0.2
  left_hand_thumb_1_joint: 0.3
  left_hand_thumb_2_joint: 0.8
  left_hand_index_0_joint: -0.3
  left_hand_middle_0_joint: -0.3
task:
  type: position
  frame: left_hand_thumb_2_link
  point: [0.0, -0.045, 0.0]        # the thumb's pad, in its link's frame (its mesh ends at y = -0.052)
trajectory:
  start_time: 0.2
  duration: 3.0
  displacement: [0.0, 0.10, 0.0]   # m, in the pelvis frame
controller:
  scheme: hand_arm
  period: 0.005
  arm_group: left_arm
  hand_group: left_thumb
  gain: adaptive                   # lambda_n of eq. 11
  feed_forward: true               # eq. 8
  restoring_gain: 2.0              # K of eq. 19, 1/s
  schedule:
    behaviour: hand_first_then_arm
    threshold_fraction: 0.9
    max_error: 0.002               # ||e||_max of eq. 20, m
    latch: true
plant:
  dt: 0.001
  gravity: [0, 0, -9.81]
run:
  clock: lockstep
  duration: 4.0
