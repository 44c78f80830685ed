# Memo section 7's third proposal, "rules based also on the effective dynamic capabilities of the individual
# joints", on Figs. 11-13's line (default.yaml) run 4x faster: 0.12 m in 1 s instead of 4 s. With the memo's
# static rule the finger's demand reaches its 3 rad/s limit (f1_joint3 is clamped) before a threshold or the
# error hands the task over; with the dynamic rule the task goes to the arm when a finger joint's demanded
# velocity reaches 0.8 of its limit, or its demanded acceleration 0.8 of its effort over the inertia it moves.
# tools/beyond_figures.sh runs it beside the static rule (both fractions 0), on the ODE plant and the kinematic one.
name: dynamic_rule_puma_fast
robot: ../robots/puma560_finger.yaml
initial_q: [0, 0.7854, -3.1416, 0, 0.7854, 0, 0, 0.6, 0.9]   # as default.yaml
task:
  type: position
  frame: f1_tip
trajectory:
  start_time: 0.2
  duration: 1.0                    # default.yaml's 4.0 s, 4x faster
  displacement: [0.0, 0.12, 0.0]   # m, in the base frame
controller:
  scheme: hand_arm
  period: 0.005
  arm_group: arm
  hand_group: finger
  gain: adaptive                   # lambda_n of eq. 11
  feed_forward: false
  restoring_gain: 2.0              # K of eq. 19, 1/s
  schedule:
    behaviour: hand_first_then_arm
    threshold_fraction: 0.9
    max_error: 0.002               # ||e||_max of eq. 20, m
    latch: true
    velocity_fraction: 0.8         # of the URDF's 3 rad/s
    acceleration_fraction: 0.8     # of effort / inertia: 6,596, 3,571 and 19,485 rad/s^2 at the start
plant:
  dt: 0.001
  gravity: [0, 0, -9.81]
  sensors:
    - link: f1_tip
run:
  clock: lockstep
  duration: 2.0
