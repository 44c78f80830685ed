#!/usr/bin/python3
"""Asserts the memo's whole-hand claims (§4.6, issue 6; no figure in the memo) on the CSVs that
handarm-whole-hand wrote: the object moved by the hand only (case 1, P_H) and by the arm only (case 2,
P_P), and the grasp triangle deformed (case 3), which P_P cannot do and P_H can.

Usage: check_whole_hand.py DIR    (exit 1 if a claim fails)
"""
import csv
import math
import os
import sys

failures = []


def claim(ok, text):
    print(("ok   " if ok else "FAIL ") + text)
    if not ok:
        failures.append(text)


class Case:
    def __init__(self, directory, name):
        with open(os.path.join(directory, name), newline="") as f:
            self.rows = [{key: float(value) for key, value in row.items()} for row in csv.DictReader(f)]
        joints = [key for key in self.rows[0] if key.startswith("q_")]
        self.arm = [j for j in joints if not j.startswith(("q_f1_", "q_f2_", "q_thumb_"))]
        self.hand = [j for j in joints if j not in self.arm]
        self.first, self.last = self.rows[0], self.rows[-1]

    def moved(self, joints):
        return max(abs(row[j] - self.first[j]) for row in self.rows for j in joints)

    @staticmethod
    def vector(row, prefix, names):
        return [row[f"{prefix}{n}"] for n in names]

    def object_error(self, row):
        return math.dist(self.vector(row, "od_", ["x_m", "y_m", "z_m"]), self.vector(row, "o_", ["x_m", "y_m", "z_m"]))

    def object_move(self):
        """How far the object is asked to move (m) and to turn (rad)."""
        return (math.dist(self.vector(self.last, "od_", ["x_m", "y_m", "z_m"]),
                          self.vector(self.first, "o_", ["x_m", "y_m", "z_m"])), self.last["rotation_d_rad"])

    def d(self, row):
        return self.vector(row, "d_", ["12_m", "23_m", "31_m"])

    def d_error(self, row):
        return math.dist(self.vector(row, "dd_", ["12_m", "23_m", "31_m"]), self.d(row))

    def d_change(self):
        return max(math.dist(self.d(row), self.d(self.first)) for row in self.rows)


def object_reaches_goal(case, label):
    move, turn = case.object_move()
    error, turn_error = case.object_error(case.last), case.last["orientation_error_rad"]
    claim(error < 0.01 * move and turn_error < 0.01 * turn,
          f"{label}: the object reaches its goal ({move * 1e3:.1f} mm, {turn:.3f} rad away): at t = "
          f"{case.last['t_s']:g} s {error * 1e3:.4f} mm, {turn_error:.1e} rad (limit 1 %)")


def main():
    directory = sys.argv[1]
    case1 = Case(directory, "whole_hand_case1.csv")
    claim(case1.moved(case1.arm) == 0 and case1.moved(case1.hand) > 0.01,
          f"case 1 (P_H): the arm stands still ({case1.moved(case1.arm):g} rad), the fingers move "
          f"({case1.moved(case1.hand):.3f} rad)")
    object_reaches_goal(case1, "case 1 (P_H)")
    print(f"info case 1: the grasp triangle, held by the task (d_d = d(0)), changes by up to "
          f"{case1.d_change() * 1e3:.3f} mm, {case1.d_error(case1.last) * 1e3:.3f} mm at the end")

    case2 = Case(directory, "whole_hand_case2.csv")
    claim(case2.moved(case2.hand) == 0 and case2.moved(case2.arm) > 0.01,
          f"case 2 (P_P): the fingers stand still ({case2.moved(case2.hand):g} rad), the arm moves "
          f"({case2.moved(case2.arm):.3f} rad)")
    object_reaches_goal(case2, "case 2 (P_P)")
    claim(case2.d_change() < 1e-9, f"case 2 (P_P): the grasp triangle is rigid (d changes by {case2.d_change():.1e} m)")

    case3 = Case(directory, "whole_hand_case3.csv")
    asked = case3.d_error(case3.first)
    claim(case3.moved(case3.hand) == 0 and case3.d_change() < 1e-9
          and case3.d_error(case3.last) > 0.99 * asked,
          f"case 3 (P_P): nothing can be done for d: d changes by {case3.d_change():.1e} m, its error stays "
          f"{case3.d_error(case3.last) * 1e3:.3f} of {asked * 1e3:.3f} mm")
    drift = max(case3.object_error(row) for row in case3.rows)
    print(f"info case 3 (P_P): the arm reproduces the object motion of q̇_HA, the object drifts by "
          f"{drift * 1e3:.3f} mm")

    hand = Case(directory, "whole_hand_case3_hand.csv")
    claim(hand.moved(hand.arm) == 0 and hand.d_error(hand.last) < 0.5 * hand.d_error(hand.first),
          f"case 3 (P_H): the fingers deform the triangle: d error {hand.d_error(hand.first) * 1e3:.3f} -> "
          f"{hand.d_error(hand.last) * 1e3:.3f} mm in {hand.last['t_s']:g} s, the arm still")
    print(f"{len(failures)} claim(s) failed" if failures else "all claims hold")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
