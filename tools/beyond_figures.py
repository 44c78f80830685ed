#!/usr/bin/python3
"""The runs of tools/beyond_figures.sh side by side: the memo's scheme and a proposal of its section 7.

  tools/beyond_figures.py RUNS_DIR OUT_DIR TASK...

RUNS_DIR holds one run folder per variant and task, RUNS_DIR/{memo,matrix}/TASK. Writes OUT_DIR/beyond_TASK.csv:
t_s, then the tracking error, eq. 21's alpha_2 (the arm's share), the hand's joints and their commands
(command.csv), each once per variant: error_memo_mm, error_matrix_mm, alpha2_memo_ratio, ...,
q_<joint>_memo_rad, ..., qd_<joint>_memo_rad_s, ...
"""
import csv
import json
import os
import sys

from plant_comparison import read, write_side_by_side

VARIANTS = ["memo", "matrix"]


def load(run_dir):
    """A run's figure rows, each with its tick's commands (command.csv), and the hand's joints."""
    rows = read(os.path.join(run_dir, "figure.csv"))
    with open(os.path.join(run_dir, "command.csv"), newline="") as f:
        commands = {int(row["tick"]): row for row in csv.DictReader(f)}
    with open(os.path.join(run_dir, "run.json")) as f:
        record = json.load(f)
    hand = record["robot"]["groups"][record["config"]["resolved"]["controller"]["hand_group"]]
    for row in rows:
        command = commands[int(row["tick"])]
        row.update({f"qd_{joint}_rad_s": float(command[f"qd_{joint}_rad_s"]) for joint in hand})
    return rows, hand


def main():
    runs_dir, out = sys.argv[1:3]
    for task in sys.argv[3:]:
        loaded = {variant: load(os.path.join(runs_dir, variant, task)) for variant in VARIANTS}
        hand = loaded["memo"][1]
        columns = ["error_mm", "alpha2_ratio"] + [f"q_{j}_rad" for j in hand] + [f"qd_{j}_rad_s" for j in hand]
        write_side_by_side(os.path.join(out, f"beyond_{task}.csv"), task,
                           {variant: rows for variant, (rows, _) in loaded.items()}, columns, VARIANTS)


if __name__ == "__main__":
    main()
