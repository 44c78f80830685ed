#!/usr/bin/python3
"""Asserts the memo's whole-hand claims (§4.6, issue 6; no figure in the memo) on the figure.csv of the
handarm-run configs configs/whole_hand_case*.yaml (ODE plant, supervisor, IK, logger): the object moved
by the hand only (case 1, P_H) and by the arm only (case 2, P_P), and the grasp triangle deformed
(case 3), which P_P cannot do and P_H can.

The joints are the plant's measured ones: a joint the projector keeps still is commanded still, and its
servo deflects by what the other joints' motion makes it carry. kStill (1 mrad) bounds that deflection;
kMoves (10 mrad) is motion the task asked for.

Usage: check_whole_hand.py DIR    (exit 1 if a claim fails)
"""
import csv
import math
import os
import sys

from claims import claim, failures  # tests/reproduce/claims.py, beside this script

kStill = 1e-3  # rad
kMoves = 1e-2  # rad


def rotation_matrix(v):
    """exp([v]x) (Rodrigues)."""
    angle = math.sqrt(sum(c * c for c in v))
    if angle == 0:
        return [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]
    x, y, z = (c / angle for c in v)
    c, s, t = math.cos(angle), math.sin(angle), 1 - math.cos(angle)
    return [[t * x * x + c, t * x * y - s * z, t * x * z + s * y],
            [t * x * y + s * z, t * y * y + c, t * y * z - s * x],
            [t * x * z - s * y, t * y * z + s * x, t * z * z + c]]


def angle_between(a, b):
    """The angle of the rotation taking rotation vector b's orientation to a's (rad)."""
    ra, rb = rotation_matrix(a), rotation_matrix(b)
    trace = sum(ra[i][k] * rb[i][k] for i in range(3) for k in range(3))  # trace(Ra Rbᵀ)
    return math.acos(max(-1.0, min(1.0, (trace - 1) / 2)))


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
        return [row[f"{prefix}_{n}"] for n in names]

    def position(self, row, prefix="x"):
        return self.vector(row, prefix, ["x_m", "y_m", "z_m"])

    def rotation(self, row, prefix="x"):
        return self.vector(row, prefix, ["rx_rad", "ry_rad", "rz_rad"])

    def d(self, row, prefix="x"):
        return self.vector(row, prefix, ["d12_m", "d23_m", "d31_m"])

    def object_error(self, row):
        return math.dist(self.position(row, "xd"), self.position(row))

    def d_error(self, row):
        return math.dist(self.d(row, "xd"), self.d(row))

    def d_asked(self):
        return math.dist(self.d(self.last, "xd"), self.d(self.first))

    def d_change(self):
        return max(math.dist(self.d(row), self.d(self.first)) for row in self.rows)


def still_and_moving(case, label, still, still_name, moving, moving_name):
    claim(case.moved(still) < kStill and case.moved(moving) > kMoves,
          f"{label}: the {still_name} stay still ({case.moved(still) * 1e3:.3f} mrad, servo deflection < "
          f"{kStill * 1e3:g}), the {moving_name} move ({case.moved(moving) * 1e3:.1f} mrad)")


def object_reaches_goal(case, label):
    move = math.dist(case.position(case.last, "xd"), case.position(case.first))
    turn = angle_between(case.rotation(case.last, "xd"), case.rotation(case.first))
    error = case.object_error(case.last)
    turn_error = angle_between(case.rotation(case.last, "xd"), case.rotation(case.last))
    claim(move > 0 and turn > 0 and error < 0.01 * move and turn_error < 0.01 * turn,
          f"{label}: the object reaches its goal ({move * 1e3:.1f} mm, {turn:.3f} rad away): at t = "
          f"{case.last['t_s']:g} s {error * 1e3:.4f} mm, {turn_error:.1e} rad off (limit 1 %)")


def main():
    directory = sys.argv[1]
    case1 = Case(directory, "whole_hand_case1.csv")
    still_and_moving(case1, "case 1 (P_H)", case1.arm, "arm joints", case1.hand, "fingers")
    object_reaches_goal(case1, "case 1 (P_H)")
    print(f"info case 1: the grasp triangle, held by the task (d_d = d(0)), changes by up to "
          f"{case1.d_change() * 1e3:.3f} mm, {case1.d_error(case1.last) * 1e3:.3f} mm at the end")

    case2 = Case(directory, "whole_hand_case2.csv")
    still_and_moving(case2, "case 2 (P_P)", case2.hand, "fingers", case2.arm, "arm joints")
    object_reaches_goal(case2, "case 2 (P_P)")
    claim(case2.d_change() < 5e-5,
          f"case 2 (P_P): the grasp triangle is carried rigidly (d changes by {case2.d_change() * 1e3:.4f} mm, "
          f"limit 0.05)")

    case3 = Case(directory, "whole_hand_case3.csv")
    asked = case3.d_asked()
    claim(asked > 0 and case3.moved(case3.hand) < kStill and case3.d_change() < 5e-5
          and case3.d_error(case3.last) > 0.99 * asked,
          f"case 3 (P_P): nothing can be done for d: d changes by {case3.d_change() * 1e3:.4f} mm, its error "
          f"stays {case3.d_error(case3.last) * 1e3:.3f} of {asked * 1e3:.3f} mm, the fingers still")
    drift = max(case3.object_error(row) for row in case3.rows)
    print(f"info case 3 (P_P): the arm reproduces the object motion of q̇_HA, the object drifts by "
          f"{drift * 1e3:.3f} mm")

    hand = Case(directory, "whole_hand_case3_hand.csv")
    asked = hand.d_asked()
    claim(asked > 0 and hand.moved(hand.arm) < kStill and hand.d_error(hand.last) < 0.5 * asked,
          f"case 3 (P_H): the fingers deform the triangle: d error {hand.d_error(hand.last) * 1e3:.3f} of "
          f"{asked * 1e3:.3f} mm at t = {hand.last['t_s']:g} s (limit half), the arm still")
    print(f"{len(failures)} claim(s) failed" if failures else "all claims hold")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
