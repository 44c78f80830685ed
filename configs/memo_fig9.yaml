# The memo's force task (section 5, Figs. 9-10) on the planar robot of Fig. 5 (docs/models.md section 4): no
# motion is specified (x_d stays at the start), only a force along -x on a rigid surface at x = 1.05 m
# (the plane below; the 5 mm tip sphere touches it with the tip frame at x = 1.045). The force loop of
# Fig. 4 drives the reference towards the wall: the finger (joints 3, 4) moves first, joint 4 reaches
# its threshold (eq. 20), the arm carries the tip to the wall and presses, and once contact is detected
# the finger is restored to its initial posture q0 = q_Fd (eq. 19).
name: memo_fig9
robot: robots/planar4.yaml
# (45, -90, 20, 20) degrees: Fig. 8's arm with the finger at 20 deg, not 60: with the finger at (60, 60) the
# tip reaches at most 1.015 m from the base, never the wall, so the finger could not be restored to q0
# literally in contact (tests/test_force_loop.cpp). q_Fd is q0's finger (the default).
initial_q: [0.785398163, -1.570796327, 0.349065850, 0.349065850]
task:
  type: position
  frame: tip
force:
  sensor: tip
  desired: [-5, 0, 0]              # N on the robot: it pushes +x into the wall (docs/models.md section 4)
  ramp_time: 1.0                   # s
  # K_F, m/(N s) with the integral law: 0.05 m/s towards the wall in free space. The y entry holds
  # F_y at F_d's 0; without it the servo deflection leaves 0.86 N of friction along the wall.
  compliance: [0.01, 0.01, 0]
controller:
  scheme: hand_arm
  period: 0.005                    # s, the memo's sampling period T
  arm_group: arm
  hand_group: finger
  gain: adaptive                   # lambda_n of eq. 11
  feed_forward: true               # eq. 8
  restoring_gain: 2.0              # K of eq. 19, 1/s, as in Fig. 8
  schedule:
    behaviour: hand_first_then_arm
    max_error: 0.005               # ||e||_max of eq. 20, m
    latch: true
    # "the arm begins to move until contact with the surface is detected. Finally, during the force
    # application phase, joints 3 and 4 are restored": alpha3 = 0 until |F| first exceeds 0.5 N (in free
    # space the sensor reads up to 0.11 N, the links' accelerations).
    restore_after_contact: 0.5       # N
plant:
  dt: 0.001
  # A stiff servo (80 Hz, the largest the 1 ms step allows): the 5 N push deflects the finger servos by
  # tau / kp, 0.013 rad at 40 Hz, 0.003 rad here; at the default 10 Hz the tip lost the wall (F = 0 at
  # 10 s) with the y loop and kept 1.1 N along it without.
  servo_bandwidth: 500
  gravity: [0, 0, 0]
  environment:
    planes:
      - {name: wall, normal: [-1, 0, 0], offset: -1.05}
  sensors:
    - link: tip
run:
  clock: lockstep
  duration: 15.0
