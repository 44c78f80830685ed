#!/usr/bin/python3
"""check_memo_figures.py fails on CSVs that break the memo's claims, each doctored just past one limit
(the configs' thresholds, ‖e‖_max, F_d, contact force and the check's own constants): for every claim a
copy of the produced CSVs in which that claim alone should no longer hold. check_whole_hand.py fails on a
finger moving in case 2 and the arm-only projector deforming the triangle in case 3.

Usage: check_memo_claims_fail.py CHECK_MEMO_PY CHECK_WHOLE_HAND_PY DIR CONFIGS_DIR
"""
import math
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import check_memo_figures as memo  # noqa: E402 (the path must be set first)
from check_finger_claims_fail import fail_as_expected  # noqa: E402

JUST = 1.01  # just past a limit: 1 % beyond it
TINY = 1e-6  # rad or mm: just inside a threshold


def q_key(joint):
    return f"q_{joint}_rad"


def set_q(row, joint, value):
    row[q_key(joint)] = repr(value)


def scale_offsets(rows, joints, reference, start, end, factor):
    """Rows start..end-1: each joint's offset from `reference` times `factor`."""
    for row in rows[start:end]:
        for j in joints:
            set_q(row, j, reference[j] + factor * (float(row[q_key(j)]) - reference[j]))


def final_offset(run, reference, s, share):
    """The last row's hand offset set to `share` of the excursion after the switch (same sign)."""
    excursion = run.travel(run.rows[s:], run.hand, reference)

    def change(rows):
        for j in run.hand:
            offset = float(rows[-1][q_key(j)]) - reference[j]
            set_q(rows[-1], j, reference[j] + math.copysign(share * excursion, offset or 1.0))
        return rows
    return change


def off_the_singularity(run, s):
    """The hand's joints over the cause window moved from the most singular row towards q0, to where the
    Jacobian's smallest singular value is just over SINGULAR of q0's."""
    start = run.rows[s]["t_s"] - memo.CAUSE_WINDOW_S
    window = [i for i in range(s + 1) if run.rows[i]["t_s"] >= start]
    chain = run.hand_chain
    floor = chain.smallest_singular_value(run.q0)
    worst = min(window, key=lambda i: chain.smallest_singular_value({j: run.q(run.rows[i], j) for j in run.hand}))
    singular = {j: run.q(run.rows[worst], j) for j in run.hand}

    def between(share):
        return {j: singular[j] + share * (run.q0[j] - singular[j]) for j in run.hand}
    low, high = 0.0, 1.0
    for _ in range(60):  # bisection on the share of the way to q0
        middle = (low + high) / 2
        if chain.smallest_singular_value(between(middle)) / floor < JUST * memo.SINGULAR:
            low = middle
        else:
            high = middle
    q = between(high)

    def change(rows):
        for i in window:
            for j in run.hand:
                set_q(rows[i], j, q[j])
        return rows
    return change


class Cases:
    """The doctored copies of one figure, built from the produced run."""

    def __init__(self, source, configs, figure, config, label):
        self.run = memo.Run(source, configs, figure, config)
        self.s = self.run.switch()
        self.figure, self.label = figure, label
        self.cases = []

    def add(self, name, change, claim):
        change.__name__ = name
        self.cases.append((self.figure, change, [f"FAIL {self.label}: {claim}"]))

    def command_zigzags(self, claim):
        """A finger joint's command in the first period flipping by just over twice CHATTER_RAD_S each period, for
        one reversal more than MAX_REVERSALS."""
        key = f"qd_{self.run.hand[0]}_rad_s"
        start = self.s // 2

        def change(rows):
            for k in range(memo.MAX_REVERSALS + 3):
                row = rows[start + k]
                row[key] = repr(float(row[key]) + (1 if k % 2 else -1) * JUST * memo.CHATTER_RAD_S)
            return rows
        change.__name__ = "command_zigzags"
        self.cases.append((self.figure.replace(".csv", "_command.csv"), change, [f"FAIL {self.label}: {claim}"]))

    def arm_blocked_until_the_motion_ends(self, claim):
        trajectory = self.run.config["trajectory"]
        end = trajectory["start_time"] + trajectory["duration"]
        last = next(i for i, row in enumerate(self.run.rows) if row["t_s"] >= end)

        def change(rows):
            for row in rows[:last + 1]:
                for j in self.run.arm:
                    set_q(row, j, self.run.q0[j])
            return rows
        self.add("arm_blocked_until_the_motion_ends", change, claim)

    def hand_moves_less_first(self, claim):
        factor = memo.MOVES / JUST / self.run.travel(self.run.rows[:self.s], self.run.hand, self.run.q0)
        self.add("hand_moves_less_first",
                 lambda rows: scale_offsets(rows, self.run.hand, self.run.q0, 0, self.s, factor) or rows, claim)

    def arm_travels_less(self, claim, end=None, from_switch=False):
        """After the switch (up to row `end`), the arm's travel from q0 (or from its q at the switch) just
        under CARRIES."""
        rows = self.run.rows
        reference = {j: self.run.q(rows[self.s], j) for j in self.run.arm} if from_switch else self.run.q0
        end = len(rows) if end is None else end
        factor = memo.CARRIES / JUST / self.run.travel(rows[self.s:end], self.run.arm, reference)
        self.add("arm_travels_less",
                 lambda rows: scale_offsets(rows, self.run.arm, reference, self.s, len(rows), factor) or rows, claim)

    def arm_moves_early(self, claim):
        """An arm joint just past STILL from q0 while the hand has moved less than MOVES."""
        early = next(i for i, row in enumerate(self.run.rows)
                     if self.run.travel([row], self.run.hand, self.run.q0) > memo.MOVES / 2)
        joint = self.run.arm[0]

        def change(rows):
            set_q(rows[early], joint, self.run.q0[joint] + JUST * memo.STILL)
            return rows
        self.add("arm_moves_early", change, claim)

    def nothing_broken_before_the_switch(self, claim):
        """Every hand joint just inside its threshold and |e| just below ‖e‖_max up to the switch."""
        def change(rows):
            for row in rows[:self.s + 1]:
                for j in self.run.hand:
                    low, high = self.run.thresholds[j]
                    set_q(row, j, min(max(float(row[q_key(j)]), low + TINY), high - TINY))
                row["error_mm"] = repr(min(float(row["error_mm"]), self.run.max_error_mm - TINY))
            return rows
        self.add("nothing_broken_before_the_switch", change, claim)

    def error_reaches_the_maximum(self, claim):
        def change(rows):
            rows[self.s]["error_mm"] = repr(self.run.max_error_mm)
            return rows
        self.add("error_reaches_the_maximum", change, claim)

    def error_just_over(self, name, index, limit_mm, claim):
        def change(rows):
            rows[index]["error_mm"] = repr(JUST * limit_mm)
            return rows
        self.add(name, change, claim)

    def not_restored(self, reference, claim):
        self.add("not_restored", final_offset(self.run, reference, self.s, JUST * memo.RESTORED), claim)


def planar(source, configs):
    fig8 = Cases(source, configs, "memo_fig8.csv", "planar_line.yaml", "Fig. 8")
    fig8.arm_blocked_until_the_motion_ends("the arm starts moving during the motion")
    fig8.hand_moves_less_first("only the hand's joints move first")
    fig8.nothing_broken_before_the_switch("joints 1, 2 start when a condition of eq. 20 fails")
    fig8.error_just_over("error_after_switch", fig8.s + 10, memo.MAX_ERROR_MM, "joints 1, 2 carry the task")
    fig8.arm_travels_less("joints 1, 2 carry the task")
    fig8.not_restored(fig8.run.q0, "joints 3, 4 back at q0")

    fig7 = Cases(source, configs, "memo_fig7.csv", "memo_fig7.yaml", "Fig. 7")
    early = sum(1 for row in fig7.run.rows if row["t_s"] < fig8.run.rows[fig8.s]["t_s"])
    arm_early = fig7.run.travel(fig7.run.rows[:early], fig7.run.arm, fig7.run.q0)
    fig7.add("arm_still_early",
             lambda rows: scale_offsets(rows, fig7.run.arm, fig7.run.q0, 0, early, memo.STILL / JUST / arm_early)
             or rows, "with the basic scheme joints 1, 2 move before")
    fig7.label = "Figs. 7/8"
    fig7.error_just_over("error_over_2mm", len(fig7.run.rows) - 1, memo.MAX_ERROR_MM,
                         "tracking errors of the same order")
    return fig8.cases + fig7.cases


def no_latch(source, configs):
    cases = Cases(source, configs, "memo_fig8_no_latch.csv", "memo_fig8_no_latch.yaml", "Fig. 8 without the latch")
    run = cases.run
    cases.hand_moves_less_first("only the hand's joints move first")

    def off_threshold(rows):  # every hand joint just over 1 deg from its nearest threshold, still far from q0
        for j in run.hand:
            value = float(rows[-1][q_key(j)])
            nearest = min(run.thresholds[j], key=lambda t: abs(value - t))
            set_q(rows[-1], j, nearest + math.copysign(JUST * memo.DEG, run.q0[j] - nearest))
        return rows
    cases.add("finger_off_its_threshold", off_threshold, "the finger is not restored")

    def short_stretches(rows):  # α1 back at 1 once per stretch just shorter than CONTINUOUS_S
        dt = run.rows[1]["t_s"] - run.rows[0]["t_s"]
        every = int(memo.CONTINUOUS_S / JUST / dt)
        for i, row in enumerate(rows):
            if i % every == 0:
                row["alpha1_ratio"] = "1"
        return rows
    cases.add("alpha_in_short_stretches", short_stretches, "α1 strictly between 0 and 1")
    cases.arm_blocked_until_the_motion_ends("the arm starts moving during the motion")
    cases.nothing_broken_before_the_switch("the arm starts when a condition of eq. 20 fails")
    cases.error_just_over("error_over_2mm", len(run.rows) // 2, memo.MAX_ERROR_MM, "tracking error < 2 mm")
    return cases.cases


def force(source, configs):
    cases = Cases(source, configs, "memo_fig9_10.csv", "memo_fig9.yaml", "Fig. 9")
    run, s = cases.run, cases.s
    cases.hand_moves_less_first("only the hand's joints move first")
    cases.nothing_broken_before_the_switch("the arm starts when a finger joint reaches its threshold")
    cases.error_reaches_the_maximum("the arm starts when a finger joint reaches its threshold")
    contact_force = run.config["controller"]["schedule"]["restore_after_contact"]

    def contact_early(rows):
        rows[s - 1]["f_x_n"] = repr(-JUST * contact_force)
        return rows
    cases.add("contact_before_the_switch", contact_early, "contact")

    def arm_never_moves(rows):  # every arm joint within STILL of q0 throughout
        for row in rows:
            for j in run.arm:
                set_q(row, j, run.q0[j] + memo.STILL / JUST * math.tanh(float(row[q_key(j)]) - run.q0[j]))
        return rows
    cases.add("arm_never_moves", arm_never_moves, "the arm moves")
    contact = next(i for i, row in enumerate(run.rows)
                   if math.hypot(row["f_x_n"], row["f_y_n"], row["f_z_n"]) > contact_force)
    wall = -run.config["plant"]["environment"]["planes"][0]["offset"]

    def beyond_wall(rows):
        rows[contact]["x_x_m"] = repr(wall + TINY)
        return rows
    cases.add("tip_beyond_the_wall_at_contact", beyond_wall, "the arm carries the tip to the wall")
    cases.arm_travels_less("the arm carries the tip to the wall", end=contact + 1, from_switch=True)

    # The finger's offset at contact shrunk so that just under AFTER_CONTACT of its restoring is left.
    reference = run.reference
    at_switch = run.travel(run.rows[s:s + 1], run.hand, reference)
    at_contact = run.travel(run.rows[contact:contact + 1], run.hand, reference)
    at_end = run.travel(run.rows[-1:], run.hand, reference)
    factor = (at_end + memo.AFTER_CONTACT / JUST * (at_switch - at_end)) / at_contact
    cases.add("restored_before_contact",
              lambda rows: scale_offsets(rows, run.hand, reference, s + 1, contact + 1, factor) or rows,
              "joints 3, 4 are restored during the force phase")
    cases.not_restored(reference, "joints 3, 4 at q_Fd")

    desired = run.config["force"]["desired"]

    def force_short(rows):
        rows[-1]["f_x_n"] = repr(desired[0] - JUST * memo.FORCE_SHARE * math.hypot(*desired))
        rows[-1]["f_y_n"] = rows[-1]["f_z_n"] = "0"
        return rows
    cases.label = "Fig. 10"
    cases.add("force_short", force_short, "the measured force reaches the desired")
    return cases.cases


def puma(source, configs, figure, config, label, cause):
    cases = Cases(source, configs, figure, config, label)
    cases.arm_blocked_until_the_motion_ends("the arm starts moving during the motion")
    cases.arm_moves_early("the Puma's joints are blocked in the first period")
    if cause == "error":  # the error condition alone: a finger joint at its threshold or |e| below the maximum
        def at_threshold(rows):
            j = cases.run.hand[-1]
            set_q(rows[cases.s], j, cases.run.thresholds[j][1])
            return rows
        cases.add("finger_joint_at_its_threshold", at_threshold, "the first period ends at the error condition")

        def error_below(rows):
            """Over the cause window, x(t) moved towards x_d(t + T) to just inside ‖e‖_max (the error eq. 20 sees)."""
            start = cases.run.rows[cases.s]["t_s"] - memo.CAUSE_WINDOW_S
            for i, row in enumerate(rows[:cases.s + 1]):
                if float(row["t_s"]) < start:
                    continue
                ahead = [float(rows[i + 1][f"xd_{a}_m"]) for a in "xyz"]
                offset = [float(row[f"x_{a}_m"]) - goal for a, goal in zip("xyz", ahead)]
                length_mm = 1e3 * math.hypot(*offset)
                share = min(1.0, (cases.run.max_error_mm - TINY) / length_mm) if length_mm > 0 else 1.0
                for a, goal, d in zip("xyz", ahead, offset):
                    row[f"x_{a}_m"] = repr(goal + share * d)
                row["error_mm"] = repr(min(float(row["error_mm"]), cases.run.max_error_mm - TINY))
            return rows
        cases.add("error_below_its_maximum", error_below, "the first period ends at the error condition")
        cases.add("finger_off_the_singularity", off_the_singularity(cases.run, cases.s), "at a singularity of the finger")
    else:
        cases.nothing_broken_before_the_switch("the first period ends at a finger joint threshold")
    cases.not_restored(cases.run.q0, "the finger restored to its initial position")
    if cause == "error":  # default.yaml's line; on the threshold line the commands are not smooth
        cases.command_zigzags("every joint's command is smooth")
    cases.error_just_over("final_error", len(cases.run.rows) - 1, memo.FINAL_ERROR_MM, "the Puma accomplishes the task")
    cases.arm_travels_less("the Puma accomplishes the task")
    return cases.cases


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
    cases = (planar(source, configs) + no_latch(source, configs) + force(source, configs) +
             puma(source, configs, "memo_fig11_13.csv", "default.yaml", "Figs. 11-13", "error") +
             puma(source, configs, "memo_fig11_13_threshold.csv", "puma_finger_threshold.yaml",
                  "Figs. 11-13 (threshold line)", "threshold"))
    whole_hand = [("whole_hand_case2.csv", finger_moves, ["FAIL case 2 (P_P): the fingers stay still"]),
                  ("whole_hand_case3.csv", triangle_deformed, ["FAIL case 3 (P_P): nothing can be done for d"])]
    memo_ok = fail_as_expected([check, configs], source, cases)
    print(f"{len(cases)} doctored memo cases")
    return 0 if fail_as_expected([check_whole_hand], source, whole_hand) and memo_ok else 1


if __name__ == "__main__":
    sys.exit(main())
