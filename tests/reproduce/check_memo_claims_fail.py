#!/usr/bin/python3
"""check_memo_figures.py fails on CSVs that break the memo's claims: copies of the produced CSVs with
the arm moving before the switch (Fig. 8), a basic scheme tracking at 3 mm (Fig. 7), the measured force
10 % short of the desired (Fig. 10), and the finger left where it was at the switch (Fig. 13);
check_whole_hand.py on a finger moving in case 2 and the arm-only projector deforming the triangle in
case 3.

Usage: check_memo_claims_fail.py CHECK_MEMO_PY CHECK_WHOLE_HAND_PY DIR CONFIGS_DIR
"""
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from check_finger_claims_fail import fail_as_expected  # noqa: E402 (the path must be set first)


def arm_moves_early(rows):
    for row in rows[20:60]:
        row["q_joint1_rad"] = str(float(row["q_joint1_rad"]) + 0.01)
    return rows


def error_3mm(rows):
    rows[-1]["error_mm"] = "3"
    return rows


def force_short(rows):
    for row in rows:
        row["f_x_n"] = str(0.9 * float(row["f_x_n"]))
    return rows


def finger_stays(rows):
    switch = next(i for i, row in enumerate(rows) if float(row["alpha1_ratio"]) < 1)
    for row in rows[switch:]:
        for joint in ("f1_joint1", "f1_joint2", "f1_joint3"):
            row[f"q_{joint}_rad"] = rows[switch][f"q_{joint}_rad"]
    return rows


def finger_moves(rows):
    for row in rows[100:]:
        row["q_f2_joint2_rad"] = str(float(row["q_f2_joint2_rad"]) + 2e-3)
    return rows


def triangle_deformed(rows):
    for side in ("d12", "d23", "d31"):
        rows[-1][f"x_{side}_m"] = rows[-1][f"xd_{side}_m"]
    return rows


def main():
    check, check_whole_hand, source, configs = sys.argv[1:5]
    cases = [("memo_fig8.csv", arm_moves_early, ["FAIL Fig. 8: only joints 3, 4 move before the switch"]),
             ("memo_fig7.csv", error_3mm, ["FAIL Figs. 7/8: tracking errors of the same order and < 2 mm"]),
             ("memo_fig9_10.csv", force_short, ["FAIL Fig. 10: the measured force reaches the desired"]),
             ("memo_fig11_13.csv", finger_stays, ["FAIL Fig. 13: the finger restored to its initial position"])]
    whole_hand = [("whole_hand_case2.csv", finger_moves, ["FAIL case 2 (P_P): the fingers stay still"]),
                  ("whole_hand_case3.csv", triangle_deformed, ["FAIL case 3 (P_P): nothing can be done for d"])]
    memo_ok = fail_as_expected([check, configs], source, cases)
    return 0 if fail_as_expected([check_whole_hand], source, whole_hand) and memo_ok else 1


if __name__ == "__main__":
    sys.exit(main())
