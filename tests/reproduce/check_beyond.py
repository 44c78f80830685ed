#!/usr/bin/python3
"""Asserts what docs/beyond.md claims for the memo's section 7 proposals, on tools/beyond_figures.sh's CSVs
(beyond_TASK.csv: the memo's scheme and the proposal on the same task, side by side).

The matrix gain (gain: matrix; Lambda_n, eq. 11's optimal step over three conjugate directions; the "beyond"
columns), on Fig. 8's
planar line, Figs. 11-13's Puma + finger line along -x and the G1's arm + Dex3 thumb, against the memo's scalar
lambda_n there:
- it tracks closer: RMS error at most RMS_SHARE of the scalar gain's, and no larger a peak;
- its hand commands are smooth (at most MAX_REVERSALS periods where a joint's command turns back by more than
  CHATTER_RAD_S each way, as check_memo_figures.py counts them), where the scalar gain's zig-zag (more than
  ZIGZAG such periods on one joint: steepest descent across the error, docs/figures.md);
- it keeps the memo's split: the hand first, the arm at the same threshold (the switch, eq. 21's alpha_2 > 0,
  within SWITCH_SHIFT_S of the scalar gain's).
The iterations on the benchmark's Puma targets are test_solvers' (JacobianTranspose.*MatrixGain*).

The wrist in the hand (hand_keeps_remainder: the proximal arm only positions the hand, which is the wrist and
a finger), on pose tasks of the Puma + finger and the UR5 + Allegro index (configs/beyond/wrist_in_hand_*.yaml),
against the memo's split on the same task (the whole arm, the finger alone as the hand, eq. 11):
- while the hand carries the task the proximal arm stays still (travel at most STILL_RAD);
- a small motion (2 cm and 0.15 rad) stays within the hand's reach: no switch, where the memo's split moves the
  proximal joints by more than MOVES_RAD; a long one (15 cm and 0.3 rad) switches, and the proximal arm then
  carries the hand (more than CARRIES_RAD);
- the fingertip's position is tracked within the configs' ||e||_max (MAX_ERROR_MM).
The dynamic rule (velocity_fraction, acceleration_fraction: eq. 20 also fails when a finger joint's demanded
velocity or acceleration nears its limit), on Figs. 11-13's line 4x faster (configs/beyond/dynamic_rule_puma_fast.yaml)
on the ODE plant and the kinematic one, against the memo's static rule on the same task:
and on the UR5 + Allegro index line 4x faster (configs/beyond/dynamic_rule_ur5_allegro_fast.yaml, ODE plant):
- with the static rule the finger saturates: a finger joint's command at its URDF limit for SATURATED_ROWS rows or more;
- with the dynamic rule every finger command stays within VELOCITY_FRACTION of the limit, the arm takes over earlier,
  and the error stays below the task's DYNAMIC_MAX_ERROR_MM (on the Puma the arm's own lag on this line, one period at
  its speed), where the static rule's peak is at least PEAK_EXCESS times the dynamic rule's (the error grows while the
  finger is clamped).
The stack of tasks (controller.stack) on the whole hand (configs/beyond/stack_whole_hand.yaml: the grasp carried 3 cm
and turned 0.15 rad; the palm's orientation second, its position third), from the run's own figure.csv:
- the grasp (priority 1) is tracked within STACK_GRASP_MM; the palm's orientation (priority 2) is held within
  STACK_ORIENTATION_RAD, the fingers turning the object within the grasp, where with the memo's scheme alone (the
  same task without the stack, the "memo" columns) the palm turns by STACK_MEMO_TURN_RAD or more;
- the palm's position (priority 3) conflicts with both and gives way: its error, which the table reports, reaches
  STACK_CONFLICT_MM or more;
on the UR5 + Allegro index line (configs/beyond/stack_ur5_allegro.yaml) with the palm's orientation (2) and the index's
posture (3), which the ten joints have room for: each held within its STACK_UR5_* bound, the line tracked.
check_beyond_fail.py doctors copies just past each limit.

Usage: check_beyond.py DIR    (exit 1 if a claim fails)
"""
import csv
import math
import os
import sys

from claims import claim, failures  # tests/reproduce/claims.py, beside this script

RMS_SHARE = 0.6
CHATTER_RAD_S = 0.05  # as check_memo_figures.py
MAX_REVERSALS = 2
ZIGZAG = 40
SWITCH_SHIFT_S = 0.2
MATRIX_GAIN = {"planar_line": "Fig. 8's planar line", "puma_finger_threshold": "Figs. 11-13's line along -x",
               "g1_thumb_line": "the G1's arm + Dex3 thumb"}
STILL_RAD = 1e-4  # the wrist in the hand: the proximal arm's travel while the hand carries the task
MOVES_RAD = 1e-2  # travel that is motion, not a servo's deflection
CARRIES_RAD = 0.05  # the proximal arm's travel once it carries the hand
MAX_ERROR_MM = 2.0  # the configs' ||e||_max of eq. 20
# (task, label, the proximal arm's joints, whether the motion stays within the wrist and finger's reach)
WRIST_IN_HAND = [("wrist_in_hand_puma_small", "the Puma + finger, 2 cm and 0.15 rad", ["joint1", "joint2", "joint3"],
                  True),
                 ("wrist_in_hand_puma_long", "the Puma + finger, 15 cm and 0.3 rad", ["joint1", "joint2", "joint3"],
                  False),
                 ("wrist_in_hand_ur5_allegro", "the UR5 + Allegro index, 2 cm and 0.15 rad",
                  ["shoulder_pan_joint", "shoulder_lift_joint", "elbow_joint"], True)]

# (task, label, the hand joints' velocity limit in their URDF (rad/s), DYNAMIC_MAX_ERROR_MM): the dynamic rule's runs
DYNAMIC_RULE = [("dynamic_rule_puma_ode", "the Puma + finger's line 4x faster, ODE plant", 3.0, 1.5),
                ("dynamic_rule_puma_kinematic", "the Puma + finger's line 4x faster, kinematic plant", 3.0, 1.5),
                ("dynamic_rule_ur5_allegro", "the UR5 + Allegro index line 4x faster, ODE plant", 7.0, 3.0)]
VELOCITY_FRACTION = 0.8  # the configs'
AT_LIMIT = 0.999  # a command at this share of its limit or more is the clamp's
SATURATED_ROWS = 3
PEAK_EXCESS = 1.15

STACK_GRASP_MM = 0.5
STACK_ORIENTATION_RAD = 0.005
STACK_CONFLICT_MM = 20.0
STACK_MEMO_TURN_RAD = 0.05  # the palm's turn with the memo's scheme alone
STACK_ORIENTATION = "stack1_orientation_palm_error_{}_rad"
STACK_POSITION = "stack2_position_palm_error_{}_mm"
# The UR5 + Allegro index line with the palm's orientation (2) and the index's posture (3) held: room for both.
STACK_UR5_ERROR_MM = 0.5
STACK_UR5_ORIENTATION_RAD = 1e-3
STACK_UR5_POSTURE_RAD = 0.02
STACK_UR5_COLUMNS = {"stack1_orientation_allegro_palm_link_error_rad": ("the palm's orientation (priority 2)",
                                                                         STACK_UR5_ORIENTATION_RAD, "rad"),
                     "stack2_posture_index_error_rad": ("the index finger's posture (priority 3)", STACK_UR5_POSTURE_RAD,
                                                        "rad"),
                     "error_mm": ("the fingertip's line (priority 1)", STACK_UR5_ERROR_MM, "mm")}


def read(path):
    with open(path, newline="") as f:
        return [{key: float(value) for key, value in row.items()} for row in csv.DictReader(f)]


def rms(values):
    return math.sqrt(sum(v * v for v in values) / len(values))


def reversals(values):
    change = [b - a for a, b in zip(values, values[1:])]
    return sum(1 for a, b in zip(change, change[1:]) if a * b < 0 and min(abs(a), abs(b)) > CHATTER_RAD_S)


def commands(rows, variant):
    """{joint: its command over the rows} of the variant."""
    suffix = f"_{variant}_rad_s"
    return {key[3:-len(suffix)]: [row[key] for row in rows] for key in rows[0]
            if key.startswith("qd_") and key.endswith(suffix)}


def switch(rows, variant):
    return next((row["t_s"] for row in rows if row[f"alpha2_{variant}_ratio"] > 0), None)


def matrix_gain(directory, task, label):
    rows = read(os.path.join(directory, f"beyond_{task}.csv"))
    errors = {v: [row[f"error_{v}_mm"] for row in rows] for v in ("memo", "beyond")}
    ratio = rms(errors["beyond"]) / rms(errors["memo"])
    claim(ratio <= RMS_SHARE, f"{label}: the matrix gain's RMS error {rms(errors['beyond']):.3f} mm is at most "
                              f"{RMS_SHARE:g} of the scalar gain's {rms(errors['memo']):.3f} mm ({ratio:.2f})")
    claim(max(errors["beyond"]) <= max(errors["memo"]),
          f"{label}: the matrix gain's peak error {max(errors['beyond']):.3f} mm is no larger than the scalar "
          f"gain's {max(errors['memo']):.3f} mm")
    smooth = {joint: reversals(values) for joint, values in commands(rows, "beyond").items()}
    worst = max(smooth, key=smooth.get)
    claim(smooth[worst] <= MAX_REVERSALS, f"{label}: the matrix gain's hand commands are smooth: at most "
                                          f"{MAX_REVERSALS} reversals ({worst}: {smooth[worst]})")
    memo = {joint: reversals(values) for joint, values in commands(rows, "memo").items()}
    worst = max(memo, key=memo.get)
    claim(memo[worst] > ZIGZAG, f"{label}: the scalar gain's hand commands zig-zag: more than {ZIGZAG} "
                                f"reversals ({worst}: {memo[worst]})")
    shifts = {v: switch(rows, v) for v in ("memo", "beyond")}
    claim(None not in shifts.values() and abs(shifts["beyond"] - shifts["memo"]) <= SWITCH_SHIFT_S,
          f"{label}: the arm takes over with the matrix gain as with the scalar one, within {SWITCH_SHIFT_S:g} s "
          f"(at {shifts['beyond']} s and {shifts['memo']} s)")


def travel(rows, joints, variant):
    """The joints' largest offset from their first row's values over the rows (rad)."""
    return max((abs(row[f"q_{j}_{variant}_rad"] - rows[0][f"q_{j}_{variant}_rad"]) for row in rows for j in joints),
               default=0.0)


def wrist_in_hand(directory, task, label, proximal, within_reach):
    rows = read(os.path.join(directory, f"beyond_{task}.csv"))
    switch_s = switch(rows, "beyond")
    before = [row for row in rows if switch_s is None or row["t_s"] < switch_s]
    moved = travel(before, proximal, "beyond")
    claim(moved <= STILL_RAD, f"{label}: with the wrist in the hand the proximal arm stays still while the hand "
                              f"carries the task: {moved:.2e} rad at most, below {STILL_RAD:g}")
    if within_reach:
        claim(switch_s is None, f"{label}: the motion stays within the wrist and finger's reach: no switch to the "
                                f"arm (at {switch_s} s)")
        memo = travel(rows, proximal, "memo")
        claim(memo > MOVES_RAD, f"{label}: with the memo's split (the finger alone as the hand) the proximal arm "
                                f"moves: {memo:.3f} rad, more than {MOVES_RAD:g}")
    else:
        carried = travel([row for row in rows if row not in before], proximal, "beyond")
        claim(switch_s is not None and carried > CARRIES_RAD,
              f"{label}: beyond the hand's reach the proximal arm takes over: switch at {switch_s} s, then "
              f"{carried:.3f} rad, more than {CARRIES_RAD:g}")
    worst = max(row["error_beyond_mm"] for row in rows)
    claim(worst <= MAX_ERROR_MM, f"{label}: the fingertip's position is tracked within eq. 20's ||e||_max: "
                                 f"{worst:.3f} mm at most, up to {MAX_ERROR_MM:g}")


def dynamic_rule(directory, task, label, limit, max_error_mm):
    rows = read(os.path.join(directory, f"beyond_{task}.csv"))
    speeds = {v: {joint: [abs(x) for x in values] for joint, values in commands(rows, v).items()}
              for v in ("memo", "beyond")}
    clamped = {joint: sum(1 for x in values if x >= AT_LIMIT * limit)
               for joint, values in speeds["memo"].items()}
    worst = max(clamped, key=clamped.get)
    claim(clamped[worst] >= SATURATED_ROWS, f"{label}: with the static rule the finger saturates: {worst}'s command "
                                            f"at its {limit:g} rad/s limit for {clamped[worst]} "
                                            f"rows, at least {SATURATED_ROWS}")
    fastest = max(max(values) for values in speeds["beyond"].values())
    bound = VELOCITY_FRACTION * limit
    claim(fastest <= bound, f"{label}: with the dynamic rule every finger command stays within {VELOCITY_FRACTION:g} "
                            f"of its limit: {fastest:.3f} rad/s at most, up to {bound:g}")
    shifts = {v: switch(rows, v) for v in ("memo", "beyond")}
    claim(None not in shifts.values() and shifts["beyond"] < shifts["memo"],
          f"{label}: with the dynamic rule the arm takes over earlier (at {shifts['beyond']} s, the static rule at "
          f"{shifts['memo']} s)")
    peaks = {v: max(row[f"error_{v}_mm"] for row in rows) for v in ("memo", "beyond")}
    claim(peaks["beyond"] <= max_error_mm, f"{label}: with the dynamic rule the error stays below {max_error_mm:g} mm: "
                                           f"{peaks['beyond']:.3f} mm at most")
    claim(peaks["memo"] >= PEAK_EXCESS * peaks["beyond"],
          f"{label}: with the static rule the error grows while the finger is clamped: its peak {peaks['memo']:.3f} "
          f"mm is at least {PEAK_EXCESS:g} times the dynamic rule's {peaks['beyond']:.3f} mm")


def stack_of_tasks(directory):
    rows = read(os.path.join(directory, "beyond_stack_whole_hand.csv"))
    label = "stack of tasks, the whole hand carrying its grasp"
    orientation, position = STACK_ORIENTATION.format("beyond"), STACK_POSITION.format("beyond")
    peaks = {column: max(row[column] for row in rows)
             for column in ("error_beyond_mm", orientation, position, STACK_ORIENTATION.format("memo"))}
    claim(peaks["error_beyond_mm"] <= STACK_GRASP_MM, f"{label}: the grasp (priority 1) is tracked within "
                                                      f"{STACK_GRASP_MM:g} mm: {peaks['error_beyond_mm']:.3f} mm at most")
    claim(peaks[orientation] <= STACK_ORIENTATION_RAD,
          f"{label}: the palm's orientation (priority 2) is held within {STACK_ORIENTATION_RAD:g} rad: "
          f"{peaks[orientation]:.4f} rad at most")
    claim(peaks[position] >= STACK_CONFLICT_MM,
          f"{label}: the palm's position (priority 3) gives way to the tasks above it, and the table says by how "
          f"much: {peaks[position]:.1f} mm, at least {STACK_CONFLICT_MM:g}")
    memo_turn = peaks[STACK_ORIENTATION.format("memo")]
    claim(memo_turn >= STACK_MEMO_TURN_RAD, f"{label}: with the memo's scheme alone the palm turns with the object: "
                                            f"{memo_turn:.3f} rad, at least {STACK_MEMO_TURN_RAD:g}")


def stack_on_a_real_robot(directory):
    rows = read(os.path.join(directory, "beyond_stack_ur5_allegro.csv"))
    for column, (what, bound, unit) in STACK_UR5_COLUMNS.items():
        peak = max(row[column] for row in rows)
        claim(peak <= bound, f"stack of tasks, the UR5 + Allegro index line: {what} is held within {bound:g} {unit}: "
                             f"{peak:.4g} {unit} at most")


def main():
    directory = sys.argv[1]
    for task, label in MATRIX_GAIN.items():
        matrix_gain(directory, task, f"matrix gain, {label}")
    for task, label, proximal, within_reach in WRIST_IN_HAND:
        wrist_in_hand(directory, task, f"wrist in the hand, {label}", proximal, within_reach)
    for task, label, limit, max_error_mm in DYNAMIC_RULE:
        dynamic_rule(directory, task, f"dynamic rule, {label}", limit, max_error_mm)
    stack_of_tasks(directory)
    stack_on_a_real_robot(directory)
    print(f"{len(failures)} claim(s) failed" if failures else "all claims hold")
    sys.exit(1 if failures else 0)


if __name__ == "__main__":
    main()
