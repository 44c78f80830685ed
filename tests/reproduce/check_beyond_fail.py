#!/usr/bin/python3
"""check_beyond.py fails on CSVs that break its claims, each doctored just past one limit: for every claim of
every task a copy of the produced CSVs in which that claim alone should no longer hold.

Usage: check_beyond_fail.py CHECK_BEYOND_PY DIR
"""
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import check_beyond as beyond  # noqa: E402 (the path must be set first)
from check_finger_claims_fail import change, fail_as_expected  # noqa: E402

JUST = 1.01  # just past a limit: 1 % beyond it


def matrix_gain_cases(directory, task, label):
    figure = f"beyond_{task}.csv"
    rows = beyond.read(os.path.join(directory, figure))
    memo_rms = beyond.rms([row["error_memo_mm"] for row in rows])
    matrix_rms = beyond.rms([row["error_beyond_mm"] for row in rows])
    memo_peak = max(row["error_memo_mm"] for row in rows)
    joint = next(iter(beyond.commands(rows, "beyond")))
    switch = beyond.switch(rows, "beyond")
    middle = len(rows) // 3

    def scale_rms(doctored):  # the matrix gain's error scaled to just past RMS_SHARE of the scalar gain's
        factor = JUST * beyond.RMS_SHARE * memo_rms / matrix_rms
        for row in doctored:
            row["error_beyond_mm"] = repr(float(row["error_beyond_mm"]) * factor)
        return doctored

    def peak(doctored):
        doctored[middle]["error_beyond_mm"] = repr(JUST * memo_peak)
        return doctored

    def zigzag(doctored):  # one reversal more than MAX_REVERSALS, each just past CHATTER_RAD_S
        key = f"qd_{joint}_beyond_rad_s"
        for k in range(beyond.MAX_REVERSALS + 3):
            row = doctored[middle + k]
            row[key] = repr(float(row[key]) + (1 if k % 2 else -1) * JUST * beyond.CHATTER_RAD_S)
        return doctored

    def smooth_memo(doctored):  # the scalar gain's commands as the matrix gain's
        for row in doctored:
            for key in list(row):
                if key.startswith("qd_") and key.endswith("_memo_rad_s"):
                    row[key] = row[key.replace("_memo_", "_beyond_")]
        return doctored

    def late_switch(doctored):  # the arm's share held at 0 until just past SWITCH_SHIFT_S after the scalar gain's
        until = beyond.switch(rows, "memo") + JUST * beyond.SWITCH_SHIFT_S
        for row in doctored:
            if float(row["t_s"]) < until:
                row["alpha2_beyond_ratio"] = "0"
        return doctored

    expected = [("rms_past_the_share", scale_rms, "the matrix gain's RMS error"),
                ("peak_past_the_scalar_gains", peak, "the matrix gain's peak error"),
                ("matrix_commands_zigzag", zigzag, "the matrix gain's hand commands are smooth"),
                ("scalar_commands_smooth", smooth_memo, "the scalar gain's hand commands zig-zag"),
                ("arm_takes_over_later", late_switch, "the arm takes over with the matrix gain")]
    assert switch is not None
    return [(figure, change(f"{task}_{name}", function), [f"FAIL {label}: {text}"])
            for name, function, text in expected]


def clamp_travel(rows, joints, variant, bound):
    """Each joint's offset from its first row's value clamped to +-bound."""
    for j in joints:
        key = f"q_{j}_{variant}_rad"
        start = float(rows[0][key])
        for row in rows:
            row[key] = repr(start + max(-bound, min(bound, float(row[key]) - start)))
    return rows


def wrist_in_hand_cases(directory, task, label, proximal, within_reach):
    figure = f"beyond_{task}.csv"
    rows = beyond.read(os.path.join(directory, figure))
    joint = f"q_{proximal[0]}_beyond_rad"
    middle = len(rows) // 3
    switch = beyond.switch(rows, "beyond")
    assert switch is None or rows[middle]["t_s"] < switch

    def arm_moves(doctored):  # a proximal joint just past STILL_RAD from its start while the hand carries the task
        doctored[middle][joint] = repr(float(doctored[0][joint]) + JUST * beyond.STILL_RAD)
        return doctored

    def error_past_the_bound(doctored):
        doctored[middle]["error_beyond_mm"] = repr(JUST * beyond.MAX_ERROR_MM)
        return doctored

    def switches(doctored):
        doctored[-2]["alpha2_beyond_ratio"] = "1"
        return doctored

    cases = [("arm_moves_while_the_hand_carries", arm_moves, "with the wrist in the hand the proximal arm stays still"),
             ("error_past_the_bound", error_past_the_bound, "the fingertip's position is tracked")]
    if within_reach:
        cases += [("switches_within_reach", switches, "the motion stays within the wrist and finger's reach"),
                  ("memo_arm_still", lambda d: clamp_travel(d, proximal, "memo", beyond.MOVES_RAD / JUST),
                   "with the memo's split (the finger alone as the hand) the proximal arm moves")]
    else:
        cases += [("arm_carries_less", lambda d: clamp_travel(d, proximal, "beyond", beyond.CARRIES_RAD / JUST),
                   "beyond the hand's reach the proximal arm takes over")]
    return [(figure, change(f"{task}_{name}", function), [f"FAIL {label}: {text}"]) for name, function, text in cases]


def dynamic_rule_cases(directory, task, label, limit, max_error_mm):
    figure = f"beyond_{task}.csv"
    rows = beyond.read(os.path.join(directory, figure))
    middle = len(rows) // 3
    joint = next(iter(beyond.commands(rows, "beyond")))
    memo_switch = beyond.switch(rows, "memo")
    memo_peak = max(row["error_memo_mm"] for row in rows)
    beyond_peak = max(row["error_beyond_mm"] for row in rows)

    def unclamped(doctored):  # the static rule's commands held just below the clamp's share of the limit
        bound = beyond.AT_LIMIT * limit / JUST
        for row in doctored:
            for key in list(row):
                if key.startswith("qd_") and key.endswith("_memo_rad_s"):
                    row[key] = repr(max(-bound, min(bound, float(row[key]))))
        return doctored

    def fast_finger(doctored):
        doctored[middle][f"qd_{joint}_beyond_rad_s"] = repr(JUST * beyond.VELOCITY_FRACTION * limit)
        return doctored

    def switches_with_the_static_rule(doctored):
        for row in doctored:
            if float(row["t_s"]) < memo_switch:
                row["alpha2_beyond_ratio"] = "0"
        return doctored

    def error_past_the_bound(doctored):
        doctored[middle]["error_beyond_mm"] = repr(JUST * max_error_mm)
        return doctored

    def static_peak_lower(doctored):  # the static rule's error scaled to just below PEAK_EXCESS of the dynamic's
        factor = beyond.PEAK_EXCESS * beyond_peak / memo_peak / JUST
        for row in doctored:
            row["error_memo_mm"] = repr(float(row["error_memo_mm"]) * factor)
        return doctored

    cases = [("static_rule_unclamped", unclamped, "with the static rule the finger saturates"),
             ("finger_past_the_fraction", fast_finger, "with the dynamic rule every finger command stays within"),
             ("switch_not_earlier", switches_with_the_static_rule, "with the dynamic rule the arm takes over earlier"),
             ("error_past_the_bound", error_past_the_bound, "with the dynamic rule the error stays below"),
             ("static_peak_not_higher", static_peak_lower, "with the static rule the error grows")]
    return [(figure, change(f"{task}_{name}", function), [f"FAIL {label}: {text}"]) for name, function, text in cases]


def stack_cases():
    figure = "beyond_stack_whole_hand.csv"
    label = "stack of tasks, the whole hand carrying its grasp"
    position, memo_turn = beyond.STACK_POSITION.format("beyond"), beyond.STACK_ORIENTATION.format("memo")

    def at_row(column, value):
        def apply(doctored):
            doctored[len(doctored) // 3][column] = repr(value)
            return doctored
        return apply

    def held_below(column, bound):  # the column held just below `bound` on every row
        def apply(doctored):
            for row in doctored:
                row[column] = repr(min(float(row[column]), bound / JUST))
            return doctored
        return apply

    cases = [("grasp_past_its_bound", at_row("error_beyond_mm", JUST * beyond.STACK_GRASP_MM), "the grasp (priority 1)"),
             ("palm_turns", at_row(beyond.STACK_ORIENTATION.format("beyond"), JUST * beyond.STACK_ORIENTATION_RAD),
              "the palm's orientation (priority 2) is held"),
             ("no_conflict", held_below(position, beyond.STACK_CONFLICT_MM), "the palm's position (priority 3) gives way"),
             ("memo_palm_still", held_below(memo_turn, beyond.STACK_MEMO_TURN_RAD),
              "with the memo's scheme alone the palm turns")]
    return [(figure, change(f"stack_{name}", function), [f"FAIL {label}: {text}"]) for name, function, text in cases]


def stack_ur5_cases():
    figure = "beyond_stack_ur5_allegro.csv"
    cases = []
    for column, (what, bound, _) in beyond.STACK_UR5_COLUMNS.items():
        def past(doctored, column=column, bound=bound):
            doctored[len(doctored) // 3][column] = repr(JUST * bound)
            return doctored
        cases.append((figure, change(f"stack_ur5_{column}_past_its_bound", past),
                      [f"FAIL stack of tasks, the UR5 + Allegro index line: {what} is held"]))
    return cases


def main():
    check, directory = sys.argv[1:3]
    cases = []
    for task, label in beyond.MATRIX_GAIN.items():
        cases += matrix_gain_cases(directory, task, f"matrix gain, {label}")
    for task, label, proximal, within_reach in beyond.WRIST_IN_HAND:
        cases += wrist_in_hand_cases(directory, task, f"wrist in the hand, {label}", proximal, within_reach)
    for task, label, limit, max_error_mm in beyond.DYNAMIC_RULE:
        cases += dynamic_rule_cases(directory, task, f"dynamic rule, {label}", limit, max_error_mm)
    cases += stack_cases() + stack_ur5_cases()
    sys.exit(0 if fail_as_expected([check], directory, cases) else 1)


if __name__ == "__main__":
    main()
