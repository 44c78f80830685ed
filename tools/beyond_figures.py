#!/usr/bin/python3
"""The runs of tools/beyond_figures.sh side by side: the memo's scheme and a proposal of its section 7.

  tools/beyond_figures.py RUNS_DIR OUT_DIR TASK...

RUNS_DIR holds one run folder per variant and task, RUNS_DIR/{memo,beyond}/TASK. Writes OUT_DIR/beyond_TASK.csv:
t_s, then the tracking error, eq. 21's alpha_2 (the arm's share), every joint of the proposal's arm and hand
groups and the commands of its hand's, each once per variant: error_memo_mm, error_beyond_mm, alpha2_memo_ratio,
..., q_<joint>_memo_rad, ..., qd_<joint>_memo_rad_s, ...
"""
import csv
import json
import os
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


def main():
    runs_dir, out = sys.argv[1:3]
    for task in sys.argv[3:]:
        loaded = {variant: load(os.path.join(runs_dir, variant, task)) for variant in VARIANTS}
        _, arm, hand = loaded["beyond"]
        columns = (["error_mm", "alpha2_ratio"] + [f"q_{j}_rad" for j in arm + hand] +
                   [f"qd_{j}_rad_s" for j in hand])
        write_side_by_side(os.path.join(out, f"beyond_{task}.csv"), task,
                           {variant: rows for variant, (rows, _, _) in loaded.items()}, columns, VARIANTS)


if __name__ == "__main__":
    main()
