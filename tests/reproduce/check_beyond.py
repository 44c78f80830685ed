#!/usr/bin/python3
"""Asserts what docs/beyond.md claims for the memo's section 7 proposals, on tools/beyond_figures.sh's CSVs
(beyond_TASK.csv: the memo's scheme and the proposal on the same task, side by side).

The matrix gain (gain: matrix; Lambda_n, eq. 11's optimal step over three conjugate directions), on Fig. 8's
planar line, Figs. 11-13's Puma + finger line along -x and the G1's arm + Dex3 thumb, against the memo's scalar
lambda_n there:
- it tracks closer: RMS error at most RMS_SHARE of the scalar gain's, and no larger a peak;
- its hand commands are smooth (at most MAX_REVERSALS periods where a joint's command turns back by more than
  CHATTER_RAD_S each way, as check_memo_figures.py counts them), where the scalar gain's zig-zag (more than
  ZIGZAG such periods on one joint: steepest descent across the error, docs/figures.md);
- it keeps the memo's split: the hand first, the arm at the same threshold (the switch, eq. 21's alpha_2 > 0,
  within SWITCH_SHIFT_S of the scalar gain's).
The iterations on the benchmark's Puma targets are test_solvers' (JacobianTranspose.*MatrixGain*).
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
TASKS = {"planar_line": "Fig. 8's planar line", "puma_finger_threshold": "Figs. 11-13's line along -x",
         "g1_thumb_line": "the G1's arm + Dex3 thumb"}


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
    errors = {v: [row[f"error_{v}_mm"] for row in rows] for v in ("memo", "matrix")}
    ratio = rms(errors["matrix"]) / rms(errors["memo"])
    claim(ratio <= RMS_SHARE, f"{label}: the matrix gain's RMS error {rms(errors['matrix']):.3f} mm is at most "
                              f"{RMS_SHARE:g} of the scalar gain's {rms(errors['memo']):.3f} mm ({ratio:.2f})")
    claim(max(errors["matrix"]) <= max(errors["memo"]),
          f"{label}: the matrix gain's peak error {max(errors['matrix']):.3f} mm is no larger than the scalar "
          f"gain's {max(errors['memo']):.3f} mm")
    smooth = {joint: reversals(values) for joint, values in commands(rows, "matrix").items()}
    worst = max(smooth, key=smooth.get)
    claim(smooth[worst] <= MAX_REVERSALS, f"{label}: the matrix gain's hand commands are smooth: at most "
                                          f"{MAX_REVERSALS} reversals ({worst}: {smooth[worst]})")
    memo = {joint: reversals(values) for joint, values in commands(rows, "memo").items()}
    worst = max(memo, key=memo.get)
    claim(memo[worst] > ZIGZAG, f"{label}: the scalar gain's hand commands zig-zag: more than {ZIGZAG} "
                                f"reversals ({worst}: {memo[worst]})")
    shifts = {v: switch(rows, v) for v in ("memo", "matrix")}
    claim(None not in shifts.values() and abs(shifts["matrix"] - shifts["memo"]) <= SWITCH_SHIFT_S,
          f"{label}: the arm takes over with the matrix gain as with the scalar one, within {SWITCH_SHIFT_S:g} s "
          f"(at {shifts['matrix']} s and {shifts['memo']} s)")


def main():
    directory = sys.argv[1]
    for task, label in TASKS.items():
        matrix_gain(directory, task, f"matrix gain, {label}")
    print(f"{len(failures)} claim(s) failed" if failures else "all claims hold")
    sys.exit(1 if failures else 0)


if __name__ == "__main__":
    main()
