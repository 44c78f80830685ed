#!/usr/bin/python3
"""Asserts the memo's claims (Melchiorri & Salisbury, §5-6, issue 6) on the figure CSVs that
tools/memo_figures.sh wrote from handarm-run: Figs. 7/8 (planar line, basic and modified scheme), Figs.
9/10 (force task on the wall at x = 1.05), Figs. 11-13 (Puma + finger line). Thresholds, q0, q_Fd,
‖e‖_max and F_d come from the configs and the robots' URDFs, the rest from the CSVs.

Usage: check_memo_figures.py DIR CONFIGS_DIR    (exit 1 if a claim fails)
"""
import csv
import math
import os
import sys
import xml.etree.ElementTree as ElementTree

import yaml

from claims import claim, failures  # tests/reproduce/claims.py, beside this script

DEG = math.pi / 180
STILL = 1e-3  # rad: a joint "blocked" by the schedule moves no more than its servo's lag


def rows_of(directory, name):
    with open(os.path.join(directory, name), newline="") as f:
        return [{key: float(value) for key, value in row.items()} for row in csv.DictReader(f)]


class Run:
    """A figure CSV with the config that produced it."""

    def __init__(self, directory, configs, figure, config):
        self.rows = rows_of(directory, figure)
        with open(os.path.join(configs, config)) as f:
            self.config = yaml.safe_load(f)
        robot_path = os.path.join(configs, self.config["robot"])
        with open(robot_path) as f:
            robot = yaml.safe_load(f)
        urdf = ElementTree.parse(os.path.join(os.path.dirname(robot_path), robot["urdf"]))
        self.limits = {joint.get("name"): (float(limit.get("lower")), float(limit.get("upper")))
                       for joint in urdf.iter("joint") if (limit := joint.find("limit")) is not None}
        self.joints = [key[2:-4] for key in self.rows[0] if key.startswith("q_")]
        self.q0 = dict(zip(self.joints, self.config["initial_q"]))
        schedule = self.config["controller"].get("schedule", {})
        self.max_error_mm = schedule.get("max_error", math.inf) * 1e3
        self.fraction = schedule.get("threshold_fraction", 0.9)  # gain_schedule.hpp's default

    def q(self, row, joint):
        return row[f"q_{joint}_rad"]

    def switch(self):
        """Index of the first row with α1 < 1 (the hand -> arm switch of eq. 22), or None."""
        return next((i for i, row in enumerate(self.rows) if row["alpha1_ratio"] < 1), None)

    def switch_during_motion(self, label, arm):
        """Claims that the schedule hands the task to `arm` before the trajectory ends; the switch's row or None."""
        trajectory = self.config["trajectory"]
        motion_end = trajectory["start_time"] + trajectory["duration"]
        s = self.switch()
        claim(s is not None and self.rows[s]["t_s"] < motion_end,
              f"{label}: the schedule switches to the {arm} during the motion (t = "
              f"{self.rows[s]['t_s'] if s is not None else 'never'} s, motion ends at {motion_end:g} s)")
        return s

    def travel(self, rows, joints, reference):
        return max(abs(self.q(row, j) - reference[j]) for row in rows for j in joints)

    def beyond_threshold(self, row, joints):
        """Joints at or beyond q_T: the middle `fraction` of their range (eq. 20)."""
        out = []
        for j in joints:
            low, high = self.limits[j]
            margin = (1 - self.fraction) / 2 * (high - low)
            if self.q(row, j) <= low + margin or self.q(row, j) >= high - margin:
                out.append(j)
        return out

    def restored(self, label, joints, reference, after):
        """The joints end at `reference`: their offset at the end is below 1 % of their largest one."""
        excursion = self.travel(self.rows[after:], joints, reference)
        offset = self.travel(self.rows[-1:], joints, reference)
        claim(offset < 0.01 * excursion,
              f"{label}: restored, offset at t = {self.rows[-1]['t_s']:g} s {offset:.2e} rad, "
              f"below 1 % of the excursion after the switch, {excursion:.3f} rad")


def max_error(run, start=0):
    return max(row["error_mm"] for row in run.rows[start:])


def planar_line(directory, configs):
    basic = Run(directory, configs, "memo_fig7.csv", "memo_fig7.yaml")
    modified = Run(directory, configs, "memo_fig8.csv", "planar_line.yaml")
    arm, finger = ["joint1", "joint2"], ["joint3", "joint4"]
    s = modified.switch_during_motion("Fig. 8", "arm")
    if s is None:
        return
    before = modified.rows[:s]
    arm_before = modified.travel(before, arm, modified.q0)
    finger_before = modified.travel(before, finger, modified.q0)
    claim(arm_before < STILL and finger_before > 10 * DEG,
          f"Fig. 8: only joints 3, 4 move before the switch (arm {arm_before:.2e} rad, finger "
          f"{finger_before / DEG:.1f} deg)")
    at = modified.rows[s]
    broken = modified.beyond_threshold(at, finger)
    claim(bool(broken) or at["error_mm"] >= modified.max_error_mm,
          f"Fig. 8: joints 1, 2 start when eq. 20 fails: at t = {at['t_s']:g} s joints beyond q_T {broken}, "
          f"|e| = {at['error_mm']:.3f} mm (max {modified.max_error_mm:g} mm)")
    arm_after = modified.travel(modified.rows[s:], arm, modified.q0)
    claim(arm_after > 10 * DEG and max_error(modified, s) < 2,
          f"Fig. 8: joints 1, 2 carry the task after the switch (arm travel {arm_after / DEG:.1f} deg, "
          f"max |e| {max_error(modified, s):.3f} mm)")
    modified.restored("Fig. 8: joints 3, 4 back at q0", finger, modified.q0, s)

    claim(basic.switch() is None or all(row["alpha1_ratio"] == 0 for row in basic.rows),
          "Fig. 7: the basic scheme has no schedule (α1 = 0 throughout)")
    early = [row for row in basic.rows if row["t_s"] < at["t_s"]]
    arm_early = basic.travel(early, arm, basic.q0)
    claim(arm_early > 10 * STILL, f"Fig. 7: with the basic scheme joints 1, 2 move before t = {at['t_s']:g} s "
          f"({arm_early / DEG:.2f} deg)")
    e7, e8 = max_error(basic), max_error(modified)
    claim(e7 < 2 and e8 < 2 and max(e7, e8) / min(e7, e8) < 10,
          f"Figs. 7/8: tracking errors of the same order and < 2 mm (basic {e7:.3f} mm, modified {e8:.3f} mm)")


def force_task(directory, configs):
    run = Run(directory, configs, "memo_fig9_10.csv", "memo_fig9.yaml")
    arm, finger = ["joint1", "joint2"], ["joint3", "joint4"]
    rows = run.rows
    still_xd = max(abs(row[f"xd_{a}_m"] - rows[0][f"xd_{a}_m"]) for row in rows for a in "xyz")
    claim(still_xd == 0, f"Fig. 9: no motion specified (x_d moves by {still_xd:g} m)")

    s = run.switch()
    claim(s is not None, f"Fig. 9: the schedule switches to the arm (t = {rows[s]['t_s'] if s else 'never'} s)")
    if s is None:
        return
    arm_before = run.travel(rows[:s], arm, run.q0)
    finger_before = run.travel(rows[:s], finger, run.q0)
    claim(arm_before < STILL and finger_before > 10 * DEG,
          f"Fig. 9: joints 3, 4 start the motion alone (arm {arm_before:.2e} rad, finger "
          f"{finger_before / DEG:.1f} deg)")
    broken = run.beyond_threshold(rows[s], finger)
    claim(bool(broken), f"Fig. 9: the switch comes when a finger joint reaches its threshold (t = "
          f"{rows[s]['t_s']:g} s: {broken or 'none'})")

    contact = next((i for i, row in enumerate(rows) if math.hypot(row["f_x_n"], row["f_y_n"]) > 0.5), None)
    claim(contact is not None and contact > s, f"Fig. 9: contact after the switch (t = "
          f"{rows[contact]['t_s'] if contact else 'never'} s)")
    if contact is None:
        return
    approach = max(abs(run.q(rows[contact], j) - run.q(rows[s], j)) for j in arm)
    wall = -run.config["plant"]["environment"]["planes"][0]["offset"]
    claim(approach > 5 * DEG and wall - 0.01 < rows[contact]["x_x_m"] <= wall,
          f"Fig. 9: the arm carries the tip to the wall (arm moves {approach / DEG:.1f} deg, x = "
          f"{rows[contact]['x_x_m']:.4f} m at contact, wall at {wall:g} m)")
    reference = dict(zip(finger, run.config["controller"]["hand_reference"]))
    at_contact = run.travel(rows[contact:contact + 1], finger, reference)
    at_end = run.travel(rows[-1:], finger, reference)
    claim(at_contact > 10 * at_end, f"Fig. 9: joints 3, 4 are restored during the force phase: {at_contact:.3f} rad "
          f"from q_Fd at contact, {at_end:.2e} rad at the end")
    run.restored("Fig. 9: joints 3, 4 at q_Fd", finger, reference, s)

    desired = run.config["force"]["desired"]
    last = [row for row in rows if row["t_s"] > rows[-1]["t_s"] - 1.0]
    worst = max(math.dist([row["f_x_n"], row["f_y_n"], row["f_z_n"]], desired) for row in last)
    reached_desired = all(row["fd_x_n"] == desired[0] for row in last)
    claim(reached_desired and worst < 0.01 * math.hypot(*desired),
          f"Fig. 10: the measured force reaches the desired {desired} N: over the last 1 s |F − F_d| <= "
          f"{worst:.2e} N")


def puma_finger(directory, configs):
    run = Run(directory, configs, "memo_fig11_13.csv", "default.yaml")
    puma = [j for j in run.joints if not j.startswith("f1_")]
    finger = [j for j in run.joints if j.startswith("f1_")]
    s = run.switch_during_motion("Figs. 11-13", "Puma")
    if s is None:
        return
    puma_before = run.travel(run.rows[:s], puma, run.q0)
    finger_before = run.travel(run.rows[:s], finger, run.q0)
    claim(puma_before < STILL and finger_before > 10 * DEG,
          f"Figs. 11-12: the Puma's joints are blocked in the first period ({puma_before:.2e} rad; the finger "
          f"moves {finger_before / DEG:.1f} deg)")
    run.restored("Fig. 13: the finger restored to its initial position", finger, run.q0, s)
    puma_after = run.travel(run.rows[s:], puma, run.q0)
    final_error = run.rows[-1]["error_mm"]
    claim(puma_after > 5 * DEG and final_error < 0.1,
          f"Figs. 11-12: the Puma accomplishes the task (travel {puma_after / DEG:.1f} deg, final |e| "
          f"{final_error:.2e} mm; max |e| {max_error(run):.3f} mm)")


def main():
    directory, configs = sys.argv[1], sys.argv[2]
    planar_line(directory, configs)
    force_task(directory, configs)
    puma_finger(directory, configs)
    print(f"{len(failures)} claim(s) failed" if failures else "all claims hold")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
