# The memo's force task (section 5, Fig. 4) on the Unitree G1 (robots/g1_dex3.yaml): no motion is specified,
# only a force of 5 N pressing the end of the Dex3 thumb down on a block 3 cm below it. The thumb's last
# link is its fingertip: the contact is its collision mesh (left_hand_thumb_2_link.STL) on the block, and
# the force sensor is that link's, reading what its joint transmits (the URDF has no fixed tip link). The
# force loop drives the reference down: the thumb moves first, the arm takes over at the thumb's threshold
# (eq. 20), and once contact is detected the thumb is restored to its initial posture (eq. 19) while it
# keeps pressing. The legs, waist, right arm and other fingers are held where initial_q puts them.
name: g1_thumb_press
robot: robots/g1_dex3.yaml
# The arm reaching forward with the thumb pointing down (its link's -y axis 15 degrees off -z), so that the
# push runs along the thumb's last link and the rest of the hand is at least 10 cm above the block.
initial_q:
  left_shoulder_pitch_joint: -0.82
  left_shoulder_roll_joint: 0.12
  left_shoulder_yaw_joint: -1.72
  left_elbow_joint: 0.68
  left_wrist_roll_joint: 0.57
  left_wrist_pitch_joint: 0.1
  left_wrist_yaw_joint: -0.16
  left_hand_thumb_1_joint: 0.3
  left_hand_thumb_2_joint: 0.8
  left_hand_index_0_joint: -0.3
  left_hand_middle_0_joint: -0.3
task:
  type: position
  frame: left_hand_thumb_2_link
  point: [0.0, -0.045, 0.0]        # the thumb's pad, in its link's frame (its mesh ends at y = -0.052)
force:
  sensor: left_hand_thumb_2_link
  desired: [0, 0, 5]               # N on the robot: the thumb pushes down (-z) into the block
  ramp_time: 1.0                   # s
  # K_F, m/(N s), integral law, along the push only: the thumb leans 15 degrees, so holding it takes a
  # sideways force (1.8 N, inside the friction cone); a loop across would cancel it and let the thumb creep
  # along the block (2.4 cm in 5 s) until it slid off.
  compliance: [0, 0, 0.01]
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
    # alpha3 = 0 until |F| first exceeds 2 N, the tip on the block: in free space the ODE plant's sensor
    # reads up to 1.1 N (the thumb's accelerations through its joint), and 0.5 N restored it before contact.
    restore_after_contact: 2.0
plant:
  type: ode
  dt: 0.001
  gravity: [0, 0, -9.81]
  # Stiff servos (as configs/memo_fig9.yaml): at the default 10 Hz the thumb's joints, with their small
  # inertia, give way under the 5 N push.
  servo_bandwidth: 500
  sensors:
    - link: left_hand_thumb_2_link
  environment:
    boxes:
      # top at z = -0.1355 m, 3 cm below the end of the thumb's mesh; 4 cm square under the thumb only
      - {name: block, position: [0.228, 0.004, -0.1605], size: [0.04, 0.04, 0.05]}
run:
  clock: lockstep
  duration: 8.0
