# Memo section 7's matrix gain on a robot users have: the Unitree G1's left arm and Dex3 thumb along 10 cm
# (real/g1_thumb_line.yaml, whose commands zig-zag with eq. 11's scalar gain beside eq. 8). Everything else as
# there: the thumb first, the arm at the thumb's threshold (eq. 20); the other 33 joints held.
name: matrix_gain_g1_thumb_line
robot: ../real/robots/g1_dex3.yaml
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
  gain: matrix                     # memo section 7: lambda as a matrix (docs/beyond.md)
  gain_directions: 3               # eq. 11's optimal step over 3 conjugate directions
  feed_forward: false              # eq. 8 belongs to a scalar gain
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
