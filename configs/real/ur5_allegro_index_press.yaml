# The memo's force task (section 5, Fig. 4) on the UR5 + Allegro hand (robots/ur5_allegro.yaml): no motion is
# specified, only a force of 5 N pressing the index fingertip down on a block 3 cm below it. The force loop drives
# the reference down: the finger moves first, the arm takes over at the finger's threshold (eq. 20), and once
# contact is detected the finger is restored to its initial posture (eq. 19) while the tip keeps pressing.
# The Allegro's URDF gives its fingertips collision spheres (12 mm); configs/real/g1_thumb_press.yaml is the
# press with a mesh fingertip.
name: ur5_allegro_index_press
robot: robots/ur5_allegro.yaml
# The palm facing down and the index's last phalanx pointing down (8 degrees off -z), so that the push runs
# along it: with the phalanx across the push (the palm sideways) its joint gave way and the tip slid off.
initial_q:
  shoulder_lift_joint: -1.6
  elbow_joint: 2.0
  wrist_2_joint: 1.5708
  wrist_3_joint: -1.5708
  allegro_joint_1.0: 0.3
  allegro_joint_2.0: 0.5
  allegro_joint_3.0: 0.5
  allegro_joint_12.0: 0.8               # the thumb across the palm (its range starts at 0.263)
task:
  type: position
  frame: allegro_link_3.0_tip
force:
  sensor: allegro_link_3.0_tip
  desired: [0, 0, 5]                    # N on the robot: the tip pushes down (-z) into the box
  ramp_time: 1.0                        # s
  compliance: [0.01, 0.01, 0.01]        # K_F, m/(N s), integral law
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
    # alpha3 = 0 until |F| first exceeds 2 N, the tip on the block: in free space the ODE plant's sensor
    # reads up to 1.4 N (the finger's accelerations through its joint), and 0.5 N restored it before contact.
    restore_after_contact: 2.0
plant:
  type: ode
  dt: 0.001
  gravity: [0, 0, -9.81]
  # Stiff servos (as configs/memo_fig9.yaml): at the default 10 Hz the finger's joints, with their small
  # inertia, give way under the 5 N push.
  servo_bandwidth: 500
  sensors:
    - link: allegro_link_3.0_tip
  environment:
    boxes:
      # top at z = 0.0603 m, 3 cm below the 12 mm tip sphere (the tip frame starts at z = 0.1023 m); 3 cm wide,
      # under the index finger only
      - {name: block, position: [0.5404, 0.1615, 0.0353], size: [0.08, 0.03, 0.05]}
run:
  clock: lockstep
  duration: 8.0
