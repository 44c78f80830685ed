# The memo's experiment (section 6, Figs. 11-13): the Puma 560 carrying one finger of the Salisbury hand
# (9 joints) moves the fingertip along a straight line with the modified Jacobian transpose. The finger
# carries the motion first; when eq. 20 fails (a finger joint past its threshold, or the error above
# max_error) the arm takes over and the finger is restored to its initial posture (eq. 19). Here it is the
# error: at 2.31 s the fingertip nears the finger's own singularity and the finger can no longer follow
# (docs/figures.md, Figs. 11-13).
name: puma_finger_line
robot: robots/puma560_finger.yaml
# Puma at its nominal pose qn (joint 3 at -pi, inside its -225..45 deg range), the finger half bent.
initial_q: [0, 0.7854, -3.1416, 0, 0.7854, 0, 0, 0.6, 0.9]
task:
  type: position
  frame: f1_tip
trajectory:
  start_time: 0.2
  duration: 4.0
  displacement: [0.0, 0.12, 0.0]   # m, in the base frame
controller:
  scheme: hand_arm
  period: 0.005                    # s, the memo's sampling period T
  arm_group: arm
  hand_group: finger
  gain: adaptive                   # lambda_n of eq. 11
  # Eq. 8's feed-forward off, as in the memo's discrete-time scheme (eqs. 10-11, §3): fed along Jᵀe
  # beside eq. 11's λ_n, it made the finger's commands flip sign every period (docs/figures.md).
  feed_forward: false
  restoring_gain: 2.0              # K of eq. 19, 1/s
  schedule:
    behaviour: hand_first_then_arm
    threshold_fraction: 0.9
    max_error: 0.002               # ||e||_max of eq. 20, m
    latch: true
plant:
  dt: 0.001
  gravity: [0, 0, -9.81]
  sensors:
    - link: f1_tip
run:
  clock: lockstep
  duration: 5.0
