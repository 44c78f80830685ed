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


def cases_of(directory, task, label):
    figure = f"beyond_{task}.csv"
    rows = beyond.read(os.path.join(directory, figure))
    memo_rms = beyond.rms([row["error_memo_mm"] for row in rows])
    matrix_rms = beyond.rms([row["error_matrix_mm"] for row in rows])
    memo_peak = max(row["error_memo_mm"] for row in rows)
    joint = next(iter(beyond.commands(rows, "matrix")))
    switch = beyond.switch(rows, "matrix")
    middle = len(rows) // 3

    def scale_rms(doctored):  # the matrix gain's error scaled to just past RMS_SHARE of the scalar gain's
        factor = JUST * beyond.RMS_SHARE * memo_rms / matrix_rms
        for row in doctored:
            row["error_matrix_mm"] = repr(float(row["error_matrix_mm"]) * factor)
        return doctored

    def peak(doctored):
        doctored[middle]["error_matrix_mm"] = repr(JUST * memo_peak)
        return doctored

    def zigzag(doctored):  # one reversal more than MAX_REVERSALS, each just past CHATTER_RAD_S
        key = f"qd_{joint}_matrix_rad_s"
        for k in range(beyond.MAX_REVERSALS + 3):
            row = doctored[middle + k]
            row[key] = repr(float(row[key]) + (1 if k % 2 else -1) * JUST * beyond.CHATTER_RAD_S)
        return doctored

    def smooth_memo(doctored):  # the scalar gain's commands as the matrix gain's
        for row in doctored:
            for key in list(row):
                if key.startswith("qd_") and key.endswith("_memo_rad_s"):
                    row[key] = row[key.replace("_memo_", "_matrix_")]
        return doctored

    def late_switch(doctored):  # the arm's share held at 0 until just past SWITCH_SHIFT_S after the scalar gain's
        until = beyond.switch(rows, "memo") + JUST * beyond.SWITCH_SHIFT_S
        for row in doctored:
            if float(row["t_s"]) < until:
                row["alpha2_matrix_ratio"] = "0"
        return doctored

    expected = [("rms_past_the_share", scale_rms, "the matrix gain's RMS error"),
                ("peak_past_the_scalar_gains", peak, "the matrix gain's peak error"),
                ("matrix_commands_zigzag", zigzag, "the matrix gain's hand commands are smooth"),
                ("scalar_commands_smooth", smooth_memo, "the scalar gain's hand commands zig-zag"),
                ("arm_takes_over_later", late_switch, "the arm takes over with the matrix gain")]
    assert switch is not None
    return [(figure, change(f"{task}_{name}", function), [f"FAIL {label}: {text}"])
            for name, function, text in expected]


def main():
    check, directory = sys.argv[1:3]
    cases = []
    for task, label in beyond.TASKS.items():
        cases += cases_of(directory, task, f"matrix gain, {label}")
    sys.exit(0 if fail_as_expected([check], directory, cases) else 1)


if __name__ == "__main__":
    main()
