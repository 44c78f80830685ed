#!/usr/bin/env python3
"""The configs of configs/real/ run to completion and show what their headers claim, from their tables.

Usage: check_real_configs.py HANDARM_RUN CONFIGS_DIR OUTPUT_DIR. Each run is in process (memq://, no
network), on the plant its config names and, for the lines, on the other plant too. Exit 1 naming every
claim that does not hold.
"""
import csv
import subprocess
import sys
from pathlib import Path

failures = []


def check(ok, what):
    print(("ok: " if ok else "FAILED: ") + what)
    if not ok:
        failures.append(what)


def run(handarm_run, config, output, *sets):
    command = [handarm_run, str(config), "--inproc", "--output", str(output)]
    for value in sets:
        command += ["--set", value]
    done = subprocess.run(command, capture_output=True, text=True, timeout=900)
    check(done.returncode == 0, f"{config.name} {' '.join(sets)}: exit {done.returncode} {done.stderr.strip()[-400:]}")
    return output if done.returncode == 0 else None


def table(output, name):
    with open(output / name, newline="") as f:
        return list(csv.DictReader(f))


def check_line(output, label, arm_joints, hand_joints, held, max_error_mm):
    figure = table(output, "figure.csv")
    worst = max(float(row["error_mm"]) for row in figure)
    check(worst < max_error_mm, f"{label}: the tip tracks the line within {max_error_mm} mm (worst {worst:.3f})")
    gains = table(output, "gains.csv")
    switched = [float(row["t_s"]) for row in gains if float(row["alpha2_ratio"]) > 0]
    check(bool(switched), f"{label}: the arm takes over from the hand (eq. 20)")
    if not switched:
        return
    state = table(output, "state.csv")
    start, end = state[0], state[-1]
    before = [row for row in state if float(row["t_s"]) < switched[0]]
    moved = lambda rows, joint: abs(float(rows[-1][f"q_{joint}_rad"]) - float(rows[0][f"q_{joint}_rad"]))
    check(max(moved(before, j) for j in hand_joints) > 0.05, f"{label}: the hand moves first")
    check(max(moved(before, j) for j in arm_joints) < 1e-3, f"{label}: the arm stays until the switch")
    check(max(moved([start, end], j) for j in arm_joints) > 0.02, f"{label}: the arm moves after the switch")
    check(all(moved([start, end], j) == 0 for j in held), f"{label}: the held joints stay where initial_q puts them")


def main():
    handarm_run, configs, out = sys.argv[1], Path(sys.argv[2]), Path(sys.argv[3])
    g1_arm = ["left_shoulder_pitch_joint", "left_elbow_joint", "left_wrist_roll_joint"]
    g1_thumb = ["left_hand_thumb_0_joint", "left_hand_thumb_1_joint", "left_hand_thumb_2_joint"]
    g1_held = ["left_hip_pitch_joint", "waist_yaw_joint", "right_shoulder_pitch_joint", "left_hand_index_0_joint"]
    ur5_arm = ["shoulder_pan_joint", "shoulder_lift_joint", "elbow_joint", "wrist_1_joint"]
    index = ["allegro_joint_1.0", "allegro_joint_2.0", "allegro_joint_3.0"]
    ur5_held = ["allegro_joint_5.0", "allegro_joint_12.0"]
    for plant in ("ode", "kinematic"):
        output = run(handarm_run, configs / "g1_thumb_line.yaml", out / f"g1_{plant}", f"plant.type={plant}")
        if output:
            check_line(output, f"g1_thumb_line ({plant})", g1_arm, g1_thumb, g1_held, 5.0)
        output = run(handarm_run, configs / "ur5_allegro_index_line.yaml", out / f"ur5_{plant}", f"plant.type={plant}")
        if output:
            check_line(output, f"ur5_allegro_index_line ({plant})", ur5_arm, index, ur5_held, 5.0)
    output = run(handarm_run, configs / "ur5_allegro_index_press.yaml", out / "press")
    if output:
        force = table(output, "force.csv")
        last = force[-1]
        pressing = -float(last["allegro_link_3.0_tip_base_fz_n"]) if "allegro_link_3.0_tip_base_fz_n" in last else None
        check(pressing is not None and abs(abs(pressing) - 5.0) < 0.1,
              f"ur5_allegro_index_press: the tip presses the block with 5 N at the end (reads {pressing})")
        check(int(last["allegro_link_3.0_tip_contact_count"]) == 1, "ur5_allegro_index_press: in contact at the end")
    if failures:
        print(f"{len(failures)} claim(s) failed")
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
