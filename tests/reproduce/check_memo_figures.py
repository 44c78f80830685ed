#!/usr/bin/python3
"""Asserts the memo's claims (Melchiorri & Salisbury, §5-6, issue 6) on the figure CSVs that
tools/memo_figures.sh wrote from handarm-run: Figs. 7/8 (planar line, basic and modified scheme), Fig. 8
without the latch (eqs. 20-22 as written: α1 varies continuously), Figs. 9/10 (force task on the wall at
x = 1.05), Figs. 11-13 (Puma + finger line, on the line of default.yaml and on one where a finger joint
reaches its threshold).

The switch (hand -> arm) is found from the joints' motion, the first row where an arm joint has left q0
by more than STILL, not from the run's own α columns. Thresholds, q0, q_Fd, ‖e‖_max, F_d, the wall and the
contact force come from the configs and the robots' URDFs, the rest from the CSVs. The limits the checks
add themselves are the constants below; check_memo_claims_fail.py doctors copies just past each of them.

Usage: check_memo_figures.py DIR CONFIGS_DIR    (exit 1 if a claim fails)
"""
import csv
import math
import os
import sys
import xml.etree.ElementTree as ElementTree

import numpy
import yaml

from claims import claim, failures  # tests/reproduce/claims.py, beside this script

DEG = math.pi / 180
STILL = 1e-3  # rad: a joint "blocked" by the schedule moves no more than its servo's lag
MOVES = 10 * DEG  # the part that carries the motion first turns by more than this
CARRIES = 5 * DEG  # the arm that takes over turns by more than this
MAX_ERROR_MM = 2.0  # the memo's "< 2 mm" (Figs. 7/8)
SAME_ORDER = 10.0  # "of the same order of magnitude"
RESTORED = 0.01  # restored: the final offset below this share of the excursion after the switch
CAUSE_WINDOW_S = 0.1  # the condition of eq. 20 that failed: looked for this long before the arm moved
CONTINUOUS_S = 0.1  # α1 strictly between 0 and 1 for at least this long (eq. 20's exponential)
AFTER_CONTACT = 0.5  # Fig. 9: more than this share of the finger's restoring after contact
FORCE_SHARE = 0.01  # Fig. 10: |F − F_d| below this share of |F_d| over the last second
FINAL_ERROR_MM = 0.1  # Figs. 11-13: the Puma accomplishes the task
SINGULAR = 0.01  # a singularity of the hand: its Jacobian's smallest singular value below this share of q0's
CHATTER_RAD_S = 0.05  # Figs. 11-13: a command zig-zags where its change per period reverses by more than this
MAX_REVERSALS = 2  # Figs. 11-13: reversals a joint's command may make (the switch's corner, the restoring's start)


def rows_of(directory, name):
    with open(os.path.join(directory, name), newline="") as f:
        return [{key: float(value) for key, value in row.items()} for row in csv.DictReader(f)]


def group(urdf, spec):
    """A robot description's joint group: a list of joints or the movable joints of a chain {from, to}."""
    if isinstance(spec, list):
        return spec
    parent = {joint.find("child").get("link"): joint for joint in urdf.iter("joint")}
    joints, link = [], spec["to"]
    while link != spec["from"]:
        joint = parent[link]
        if joint.get("type") != "fixed":
            joints.insert(0, joint.get("name"))
        link = joint.find("parent").get("link")
    return joints


def rotation(rpy):
    (cr, sr), (cp, sp), (cy, sy) = ((math.cos(a), math.sin(a)) for a in rpy)
    return numpy.array([[cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
                        [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
                        [-sp, cp * sr, cp * cr]])


def axis_rotation(axis, angle):
    """Rodrigues: the rotation by `angle` about the unit `axis`."""
    k = numpy.array([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]])
    return numpy.eye(3) + math.sin(angle) * k + (1 - math.cos(angle)) * k @ k


class HandChain:
    """The task frame's position in the frame of the hand's first joint's parent, as a function of the hand's
    joints (revolute and fixed joints, from the URDF): our own forward kinematics, for the hand's Jacobian."""

    def __init__(self, urdf, hand, frame):
        parent = {joint.find("child").get("link"): joint for joint in urdf.iter("joint")}
        root = next(j for j in urdf.iter("joint") if j.get("name") == hand[0]).find("parent").get("link")
        self.chain, link = [], frame
        while link != root:
            joint = parent[link]
            origin = joint.find("origin")
            xyz = [float(v) for v in origin.get("xyz", "0 0 0").split()] if origin is not None else [0, 0, 0]
            rpy = [float(v) for v in origin.get("rpy", "0 0 0").split()] if origin is not None else [0, 0, 0]
            axis = joint.find("axis")
            self.chain.insert(0, (joint.get("name") if joint.get("type") != "fixed" else None, numpy.array(xyz),
                                  rotation(rpy), numpy.array([float(v) for v in axis.get("xyz").split()])
                                  if axis is not None else None))
            link = joint.find("parent").get("link")
        self.hand = hand

    def position(self, q):
        p, r = numpy.zeros(3), numpy.eye(3)
        for name, xyz, fixed, axis in self.chain:
            p, r = p + r @ xyz, r @ fixed
            if name is not None:
                r = r @ axis_rotation(axis, q[name])
        return p

    def smallest_singular_value(self, q, h=1e-7):
        columns = []
        for j in self.hand:
            plus, minus = dict(q), dict(q)
            plus[j] += h
            minus[j] -= h
            columns.append((self.position(plus) - self.position(minus)) / (2 * h))
        return numpy.linalg.svd(numpy.array(columns).T, compute_uv=False)[-1]


class Run:
    """A figure CSV with the config that produced it."""

    def __init__(self, directory, configs, figure, config, arm=None):
        self.figure = figure
        self.rows = rows_of(directory, figure)
        with open(os.path.join(configs, config)) as f:
            self.config = yaml.safe_load(f)
        robot_path = os.path.join(configs, self.config["robot"])
        with open(robot_path) as f:
            robot = yaml.safe_load(f)
        urdf = ElementTree.parse(os.path.join(os.path.dirname(robot_path), robot["urdf"]))
        limits = {joint.get("name"): (float(limit.get("lower")), float(limit.get("upper")))
                  for joint in urdf.iter("joint") if (limit := joint.find("limit")) is not None}
        controller = self.config["controller"]
        self.arm = group(urdf, robot["groups"][controller.get("arm_group", "arm")])
        self.hand = group(urdf, robot["groups"][controller.get("hand_group", "finger")])
        self.joints = [key[2:-4] for key in self.rows[0] if key.startswith("q_")]
        self.q0 = dict(zip(self.joints, self.config["initial_q"]))
        self.reference = dict(zip(self.hand, controller.get("hand_reference", [self.q0[j] for j in self.hand])))
        schedule = controller.get("schedule", {})
        self.max_error_mm = schedule.get("max_error", math.inf) * 1e3
        fraction = schedule.get("threshold_fraction", 0.9)  # gain_schedule.hpp's default
        self.thresholds = {}
        for k, j in enumerate(self.hand):
            low, high = limits[j]
            margin = (1 - fraction) / 2 * (high - low)
            self.thresholds[j] = (schedule["threshold_lower"][k] if "threshold_lower" in schedule else low + margin,
                                  schedule["threshold_upper"][k] if "threshold_upper" in schedule else high - margin)
        self.hand_chain = HandChain(urdf, self.hand, self.config["task"]["frame"])

    def q(self, row, joint):
        return row[f"q_{joint}_rad"]

    def travel(self, rows, joints, reference):
        return max((abs(self.q(row, j) - reference[j]) for row in rows for j in joints), default=0.0)

    def switch(self):
        """Index of the first row where an arm joint is more than STILL from q0, or None."""
        return next((i for i, row in enumerate(self.rows) if self.travel([row], self.arm, self.q0) > STILL), None)

    def time(self, index):
        return self.rows[index]["t_s"] if index is not None else "never"

    def beyond_threshold(self, row):
        """Hand joints at or beyond q_T (eq. 20)."""
        return [j for j in self.hand if not self.thresholds[j][0] < self.q(row, j) < self.thresholds[j][1]]

    def schedule_error_mm(self, i):
        """The error eq. 20 sees at row i of a line: the IK steers x(t) towards the next row's x_d(t + T)."""
        if i + 1 == len(self.rows):
            return self.rows[i]["error_mm"]
        return 1e3 * math.dist([self.rows[i + 1][f"xd_{a}_m"] for a in "xyz"], [self.rows[i][f"x_{a}_m"] for a in "xyz"])

    def cause(self, s, ahead=False):
        """The conditions of eq. 20 that failed in the CAUSE_WINDOW_S before row s: (joints, error). ahead: the
        error as the IK sees it (schedule_error_mm), else the row's error_mm."""
        window = [i for i in range(s + 1) if self.rows[i]["t_s"] >= self.rows[s]["t_s"] - CAUSE_WINDOW_S]
        joints = sorted({j for i in window for j in self.beyond_threshold(self.rows[i])})
        errors = [self.schedule_error_mm(i) if ahead else self.rows[i]["error_mm"] for i in window]
        return joints, any(error >= self.max_error_mm for error in errors)

    def singularity(self, s):
        """The smallest singular value of the hand's Jacobian, least over the CAUSE_WINDOW_S before row s, as a
        share of its value at q0."""
        window = [row for row in self.rows[:s + 1] if row["t_s"] >= self.rows[s]["t_s"] - CAUSE_WINDOW_S]
        least = min(self.hand_chain.smallest_singular_value({j: self.q(row, j) for j in self.hand}) for row in window)
        return least / self.hand_chain.smallest_singular_value(self.q0)

    def hand_first(self, label, s):
        """Before the switch the arm is blocked while the hand carries the motion."""
        hand_before = self.travel(self.rows[:s], self.hand, self.q0)
        claim(s is not None and hand_before > MOVES,
              f"{label}: only the hand's joints move first (the arm within {STILL:g} rad of q0 until t = "
              f"{self.time(s)} s, while the hand turns {hand_before / DEG:.1f} deg)")

    def switch_during_motion(self, label):
        """The arm takes over before the trajectory ends; the switch's row or None."""
        trajectory = self.config["trajectory"]
        motion_end = trajectory["start_time"] + trajectory["duration"]
        s = self.switch()
        claim(s is not None and self.rows[s]["t_s"] < motion_end,
              f"{label}: the arm starts moving during the motion (t = {self.time(s)} s, motion ends at "
              f"{motion_end:g} s)")
        return s

    def restored(self, label, s, reference):
        """The hand ends at `reference`: its offset at the end is below RESTORED of its largest after s."""
        excursion = self.travel(self.rows[s:], self.hand, reference)
        offset = self.travel(self.rows[-1:], self.hand, reference)
        claim(offset < RESTORED * excursion,
              f"{label}: restored, offset at t = {self.rows[-1]['t_s']:g} s {offset:.2e} rad, below "
              f"{RESTORED:.0%} of the excursion after the switch, {excursion:.3f} rad")


def command_reversals(rows, joint):
    """The periods where the command of `joint` (command.csv's rows) turns back by more than CHATTER_RAD_S each way."""
    command = [float(row[f"qd_{joint}_rad_s"]) for row in rows]
    change = [b - a for a, b in zip(command, command[1:])]
    return sum(1 for a, b in zip(change, change[1:]) if a * b < 0 and min(abs(a), abs(b)) > CHATTER_RAD_S)


def max_error(run, start=0):
    return max(row["error_mm"] for row in run.rows[start:])


def planar_line(directory, configs):
    basic = Run(directory, configs, "memo_fig7.csv", "memo_fig7.yaml")
    modified = Run(directory, configs, "memo_fig8.csv", "planar_line.yaml")
    s = modified.switch_during_motion("Fig. 8")
    if s is None:
        return
    modified.hand_first("Fig. 8", s)
    joints, error = modified.cause(s)
    claim(bool(joints) or error,
          f"Fig. 8: joints 1, 2 start when a condition of eq. 20 fails: within {CAUSE_WINDOW_S:g} s before "
          f"t = {modified.time(s)} s joints at their threshold {joints}, |e| >= {modified.max_error_mm:g} mm: {error}")
    arm_after = modified.travel(modified.rows[s:], modified.arm, modified.q0)
    claim(arm_after > CARRIES and max_error(modified, s) < MAX_ERROR_MM,
          f"Fig. 8: joints 1, 2 carry the task after the switch (arm travel {arm_after / DEG:.1f} deg, "
          f"max |e| {max_error(modified, s):.3f} mm)")
    modified.restored("Fig. 8: joints 3, 4 back at q0", s, modified.q0)

    early = [row for row in basic.rows if row["t_s"] < modified.rows[s]["t_s"]]
    arm_early = basic.travel(early, basic.arm, basic.q0)
    claim(arm_early > STILL, f"Fig. 7: with the basic scheme joints 1, 2 move before t = {modified.time(s)} s "
          f"({arm_early / DEG:.2f} deg)")
    e7, e8 = max_error(basic), max_error(modified)
    claim(e7 < MAX_ERROR_MM and e8 < MAX_ERROR_MM and max(e7, e8) / min(e7, e8) < SAME_ORDER,
          f"Figs. 7/8: tracking errors of the same order and < {MAX_ERROR_MM:g} mm (basic {e7:.3f} mm, "
          f"modified {e8:.3f} mm)")


def longest_stretch(rows, inside):
    """The longest time (s) over consecutive rows for which inside(row) holds."""
    best, start = 0.0, None
    for row in rows:
        if inside(row):
            start = row["t_s"] if start is None else start
            best = max(best, row["t_s"] - start)
        else:
            start = None
    return best


def without_latch(directory, configs):
    """Eqs. 20-22 as written (memo_fig8_no_latch.yaml, latch: false): α1 follows eq. 20's exponential."""
    label = "Fig. 8 without the latch"
    run = Run(directory, configs, "memo_fig8_no_latch.csv", "memo_fig8_no_latch.yaml")
    stretch = longest_stretch(run.rows, lambda row: 0 < row["alpha1_ratio"] < 1)
    claim(stretch >= CONTINUOUS_S, f"{label}: α1 strictly between 0 and 1 for {stretch:.3f} s at a stretch "
          f"(at least {CONTINUOUS_S:g} s: eq. 20's exponential)")
    s = run.switch_during_motion(label)
    if s is None:
        return
    run.hand_first(label, s)
    joints, error = run.cause(s)
    claim(bool(joints) or error, f"{label}: the arm starts when a condition of eq. 20 fails (joints at their "
          f"threshold {joints}, |e| >= {run.max_error_mm:g} mm: {error})")
    worst = max_error(run)
    claim(worst < MAX_ERROR_MM, f"{label}: tracking error < {MAX_ERROR_MM:g} mm ({worst:.3f} mm)")
    # Not the memo's claim but what eqs. 20-22 as written do: the finger stays at its threshold.
    final = run.rows[-1]
    near = [j for j in run.hand if min(abs(run.q(final, j) - t) for t in run.thresholds[j]) < 1 * DEG]
    offset = run.travel([final], run.hand, run.q0)
    claim(bool(near) and offset > MOVES,
          f"{label}: the finger is not restored, it ends at its threshold ({near} within 1 deg of q_T; "
          f"{offset / DEG:.1f} deg from q0)")


def force_task(directory, configs):
    run = Run(directory, configs, "memo_fig9_10.csv", "memo_fig9.yaml")
    rows = run.rows
    s = run.switch()
    claim(s is not None, f"Fig. 9: the arm moves (t = {run.time(s)} s)")
    if s is None:
        return
    run.hand_first("Fig. 9", s)
    joints, error = run.cause(s)
    claim(bool(joints) and not error,
          f"Fig. 9: the arm starts when a finger joint reaches its threshold (within {CAUSE_WINDOW_S:g} s before "
          f"t = {run.time(s)} s: {joints or 'none'}; |e| >= ‖e‖_max: {error})")

    contact_force = run.config["controller"]["schedule"].get("restore_after_contact", 0.5)
    contact = next((i for i, row in enumerate(rows)
                    if math.hypot(row["f_x_n"], row["f_y_n"], row["f_z_n"]) > contact_force), None)
    claim(contact is not None and contact > s,
          f"Fig. 9: contact (|F| > {contact_force:g} N) after the switch (t = {run.time(contact)} s)")
    if contact is None:
        return
    approach = run.travel(rows[contact:contact + 1], run.arm, {j: run.q(rows[s], j) for j in run.arm})
    wall = -run.config["plant"]["environment"]["planes"][0]["offset"]
    claim(approach > CARRIES and wall - 0.01 < rows[contact]["x_x_m"] <= wall,
          f"Fig. 9: the arm carries the tip to the wall (arm moves {approach / DEG:.1f} deg, x = "
          f"{rows[contact]['x_x_m']:.4f} m at contact, wall at {wall:g} m)")
    reference = run.reference
    at_switch = run.travel(rows[s:s + 1], run.hand, reference)
    at_contact = run.travel(rows[contact:contact + 1], run.hand, reference)
    at_end = run.travel(rows[-1:], run.hand, reference)
    share = (at_contact - at_end) / (at_switch - at_end) if at_switch > at_end else 0.0
    claim(share > AFTER_CONTACT,
          f"Fig. 9: joints 3, 4 are restored during the force phase: {share:.0%} of the restoring after contact "
          f"(more than {AFTER_CONTACT:.0%}; {at_switch:.3f} rad from q_Fd at the switch, {at_contact:.3f} rad at "
          f"contact, {at_end:.2e} rad at the end)")
    literal = all(abs(reference[j] - run.q0[j]) < 1e-9 for j in run.hand)
    run.restored(f"Fig. 9: joints 3, 4 at q_Fd ({'= q0' if literal else '≠ q0'})", s, reference)

    desired = run.config["force"]["desired"]
    last = [row for row in rows if row["t_s"] > rows[-1]["t_s"] - 1.0]
    worst = max(math.dist([row["f_x_n"], row["f_y_n"], row["f_z_n"]], desired) for row in last)
    claim(worst < FORCE_SHARE * math.hypot(*desired),
          f"Fig. 10: the measured force reaches the desired {desired} N: over the last 1 s |F − F_d| <= "
          f"{worst:.2e} N (below {FORCE_SHARE:.0%} of |F_d|)")


def puma_finger(directory, configs, figure, config, label, cause, smooth):
    """Figs. 11-13 on one line; `cause`: 'threshold' or 'error', the condition of eq. 20 that ends the
    first period on that line; `smooth`: whether the commands are (on the threshold line eq. 11's λ_n makes the
    finger's flip, docs/figures.md)."""
    run = Run(directory, configs, figure, config)
    s = run.switch_during_motion(label)
    if s is None:
        return
    run.hand_first(f"{label}: the Puma's joints are blocked in the first period", s)
    joints, error = run.cause(s, ahead=True)
    expected = bool(joints) if cause == "threshold" else error and not joints
    claim(expected, f"{label}: the first period ends at {'a finger joint threshold' if cause == 'threshold' else 'the error condition'} "
          f"of eq. 20 (within {CAUSE_WINDOW_S:g} s before t = {run.time(s)} s: joints at their threshold "
          f"{joints or 'none'}, |x_d(t + T) - x(t)| >= {run.max_error_mm:g} mm: {error})")
    share = run.singularity(s)
    singular = share < SINGULAR
    claim(singular == (cause == "error"),
          f"{label}: {'at' if cause == 'error' else 'away from'} a singularity of the finger: its Jacobian's smallest "
          f"singular value at {share:.2%} of q0's (a singularity below {SINGULAR:.0%})")
    run.restored(f"{label}: the finger restored to its initial position", s, run.q0)
    with open(os.path.join(directory, figure.replace(".csv", "_command.csv")), newline="") as f:
        commands = list(csv.DictReader(f))
    reversals = {joint: command_reversals(commands, joint) for joint in run.joints}
    worst = max(reversals, key=reversals.get)
    text = (f"at most {MAX_REVERSALS} periods where it turns back by more than {CHATTER_RAD_S:g} rad/s each way "
            f"(most: {worst}, {reversals[worst]})")
    if smooth:
        claim(reversals[worst] <= MAX_REVERSALS, f"{label}: every joint's command is smooth, as the memo's Fig. 13: {text}")
    else:
        print(f"note {label}: not claimed, every joint's command smooth: {text}")
    puma_after = run.travel(run.rows[s:], run.arm, run.q0)
    final_error = run.rows[-1]["error_mm"]
    claim(puma_after > CARRIES and final_error < FINAL_ERROR_MM,
          f"{label}: the Puma accomplishes the task (travel {puma_after / DEG:.1f} deg, final |e| "
          f"{final_error:.2e} mm; max |e| {max_error(run):.3f} mm)")


def main():
    directory, configs = sys.argv[1], sys.argv[2]
    planar_line(directory, configs)
    without_latch(directory, configs)
    force_task(directory, configs)
    puma_finger(directory, configs, "memo_fig11_13.csv", "default.yaml", "Figs. 11-13", "error", smooth=True)
    puma_finger(directory, configs, "memo_fig11_13_threshold.csv", "puma_finger_threshold.yaml",
                "Figs. 11-13 (threshold line)", "threshold", smooth=False)
    print(f"{len(failures)} claim(s) failed" if failures else "all claims hold")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
