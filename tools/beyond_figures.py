#!/usr/bin/python3
"""The runs of tools/beyond_figures.sh side by side: the memo's scheme and a proposal of its section 7.

  tools/beyond_figures.py RUNS_DIR OUT_DIR HANDARM_KIN TASK...

RUNS_DIR holds one run folder per variant and task, RUNS_DIR/{memo,beyond}/TASK. Writes OUT_DIR/beyond_TASK.csv:
t_s, then the tracking error, eq. 21's alpha_2 (the arm's share), every joint of the proposal's arm and hand
groups and the commands of its hand's, each once per variant: error_memo_mm, error_beyond_mm, alpha2_memo_ratio,
..., q_<joint>_memo_rad, ..., qd_<joint>_memo_rad_s, ... and for a stack of tasks each lower task's error
(stack<k>_..._memo_rad, the memo's run measured as the figure table measures the stack's).
"""
import csv
import json
import math
import os
import subprocess
import sys

from plant_comparison import read, write_side_by_side

VARIANTS = ["memo", "beyond"]


def load(run_dir):
    """A run's figure rows, each with its tick's commands (command.csv), and its (arm, hand) joints."""
    rows = read(os.path.join(run_dir, "figure.csv"))
    with open(os.path.join(run_dir, "command.csv"), newline="") as f:
        commands = {int(row["tick"]): row for row in csv.DictReader(f)}
    with open(os.path.join(run_dir, "run.json")) as f:
        record = json.load(f)
    groups, controller = record["robot"]["groups"], record["config"]["resolved"]["controller"]
    for row in rows:
        command = commands[int(row["tick"])]
        row.update({key: float(value) for key, value in command.items() if key.startswith("qd_")})
    return rows, groups[controller["arm_group"]], groups[controller["hand_group"]]


def stack_errors(run_dir, stack, kin, rows):
    """Adds to a run's figure rows the stack<k>_* columns the figure table writes for a stack's lower tasks (their
    errors at the measured q, each goal where the task was at the first row), for a run without that stack (the
    memo's scheme alone): frames' poses by handarm-kin fk on the run's state.csv, postures from q."""
    with open(os.path.join(run_dir, "run.json")) as f:
        robot = json.load(f)["robot"]["path"]
    with open(os.path.join(run_dir, "state.csv"), newline="") as f:
        states = list(csv.DictReader(f))
    joints = [key[2:-4] for key in states[0] if key.startswith("q_") and key.endswith("_rad")]
    batch = os.path.join(run_dir, "q_batch.csv")
    with open(batch, "w", newline="") as f:
        writer = csv.writer(f)
        writer.writerow(joints)
        writer.writerows([row[f"q_{j}_rad"] for j in joints] for row in states)
    ticks = {int(float(row["tick"])): k for k, row in enumerate(states)}
    for index, task in enumerate(stack, start=1):
        name = f"stack{index}_{task['kind']}_{task.get('frame') or task.get('group')}"
        if task["kind"] == "posture":
            raise SystemExit(f"beyond_figures.py: {name}: a posture's error needs its joints (not written yet)")
        done = subprocess.run([kin, "fk", "--urdf", robot, "--frame", task["frame"], "--batch", batch],
                              capture_output=True, text=True, check=True)
        poses = [json.loads(line) for line in done.stdout.splitlines()]
        first = poses[ticks[int(rows[0]["tick"])]]
        for row in rows:
            pose = poses[ticks[int(row["tick"])]]
            offset = math.dist(pose["position"], first["position"])
            # R R_0ᵀ's angle, from its trace: the sum of the rows' dot products with R_0's rows.
            trace = sum(sum(a * b for a, b in zip(row_now, row_first))
                        for row_now, row_first in zip(pose["rotation"], first["rotation"]))
            angle = math.acos(max(-1.0, min(1.0, (trace - 1) / 2)))
            if task["kind"] == "position":
                row[f"{name}_error_mm"] = offset * 1e3
            elif task["kind"] == "orientation":
                row[f"{name}_error_rad"] = angle
            else:
                row[f"{name}_position_error_mm"], row[f"{name}_orientation_error_rad"] = offset * 1e3, angle


def main():
    runs_dir, out, kin = sys.argv[1:4]
    for task in sys.argv[4:]:
        loaded = {variant: load(os.path.join(runs_dir, variant, task)) for variant in VARIANTS}
        _, arm, hand = loaded["beyond"]
        columns = (["error_mm", "alpha2_ratio"] + [f"q_{j}_rad" for j in arm + hand] +
                   [f"qd_{j}_rad_s" for j in hand])
        with open(os.path.join(runs_dir, "beyond", task, "run.json")) as f:
            stack = json.load(f)["config"]["resolved"]["controller"].get("stack", [])
        if stack:  # the memo's run has no stack: its tasks' errors from its states, as the figure table has them
            stack_errors(os.path.join(runs_dir, "memo", task), stack, kin, loaded["memo"][0])
            columns += [key for key in loaded["beyond"][0][0] if key.startswith("stack")]
        write_side_by_side(os.path.join(out, f"beyond_{task}.csv"), task,
                           {variant: rows for variant, (rows, _, _) in loaded.items()}, columns, VARIANTS)


if __name__ == "__main__":
    main()
