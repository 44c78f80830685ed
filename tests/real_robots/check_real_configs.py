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


def check_press(output, label, sensor, hand_joints, held):
    """The force task's claims: 5 N held on the block to the end, the arm took over, the finger restored."""
    force = table(output, "force.csv")
    t_end = float(force[-1]["t_s"])
    settled = [row for row in force if float(row["t_s"]) >= t_end - 2.0]
    pushes = [float(row[f"{sensor}_base_fz_n"]) for row in settled]
    check(min(pushes) > 4.9 and max(pushes) < 5.1,
          f"{label}: presses the block with 5 N over the last 2 s ({min(pushes):.3f} to {max(pushes):.3f} N)")
    check(all(int(row[f"{sensor}_contact_count"]) > 0 for row in settled), f"{label}: in contact over the last 2 s")
    gains = table(output, "gains.csv")
    check(any(float(row["alpha2_ratio"]) > 0 for row in gains), f"{label}: the arm takes over from the hand (eq. 20)")
    touched = next(float(row["t_s"]) for row in force if int(row[f"{sensor}_contact_count"]) > 0)
    restoring = next((float(row["t_s"]) for row in gains if float(row["alpha3_ratio"]) > 0), None)
    check(restoring is not None and restoring >= touched,
          f"{label}: the finger is restored once the tip is on the block (eq. 19 from {restoring} s, contact {touched} s)")
    state = table(output, "state.csv")
    restored = max(abs(float(state[-1][f"q_{j}_rad"]) - float(state[0][f"q_{j}_rad"])) for j in hand_joints)
    check(restored < 0.02, f"{label}: the finger is back at its initial posture (eq. 19; {restored:.4f} rad off)")
    check(all(state[-1][f"q_{j}_rad"] == state[0][f"q_{j}_rad"] for j in held), f"{label}: the held joints stay")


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
    presses = (("ur5_allegro_index_press", "allegro_link_3.0_tip", index, ur5_held),
               ("g1_thumb_press", "left_hand_thumb_2_link", g1_thumb, g1_held))
    for name, sensor, hand_joints, held in presses:
        for plant in ("ode", "kinematic"):
            output = run(handarm_run, configs / f"{name}.yaml", out / f"{name}_{plant}", f"plant.type={plant}")
            if output:
                check_press(output, f"{name} ({plant})", sensor, hand_joints, held)
    # Why the presses set servo_bandwidth: at the default 10 Hz the finger's joints give way and the tip slides
    # off the block on the ODE plant.
    output = run(handarm_run, configs / "ur5_allegro_index_press.yaml", out / "press_soft", "plant.servo_bandwidth=0")
    if output:
        force = table(output, "force.csv")
        lost = sum(int(row["allegro_link_3.0_tip_contact_count"]) == 0 for row in force[len(force) // 2:])
        check(lost > 0, f"ur5_allegro_index_press with the default servo bandwidth: loses the block ({lost} rows)")
    if failures:
        print(f"{len(failures)} claim(s) failed")
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
