#!/usr/bin/python3
"""The runs of configs/real/ on both plants side by side (tools/real_figures.sh runs them).

  tools/real_figures.py RUNS_DIR OUT_DIR NAME...

RUNS_DIR holds one run folder per plant and config, RUNS_DIR/{ode,kinematic}/NAME; the arm's and the hand's
joints and the force sensor are read from each run's run.json. Writes to OUT_DIR:
  real_NAME.csv      t_s, then every column of the runs' figure.csv twice, <what>_ode_<unit> and
                     <what>_kinematic_<unit>, and for a force task its sensor's contact count (contact_ode_count,
                     ...) (configs/figures/real_lines.json and real_presses.json plot them)
  real_summary.csv   per config and plant (SUMMARY; nan where it does not apply):
                     max_error_mm, end_error_mm   the tracking error |x_d - x| of a line (a press has no motion
                                                  task: its x_d is the unmoved start)
                     switch_s       the schedule's switch to the arm (the first row with alpha2 > 0, eq. 21)
                     arm_moves_s    the first row where an arm joint is more than 1 mrad from q0
                     restoring_s    the first row with alpha3 > 0 (eq. 22: the hand being restored)
                     hand_peak_rad, hand_end_rad  the hand joints' largest offset from q0, over the run and at
                                                  its end (the hand restored, eq. 19)
                     contact_s      the first row the sensor's link touches something (its contact count)
                     hand_contact_rad  the hand's offset from q0 then (how much of the restoring is left)
                     free_force_n   the largest |F| the sensor reads before contact (free space)
                     peak_force_ratio  the largest |F| from contact on, over |F_d|
                     settled_s      the time from which |F - F_d| stays below 2 % of |F_d|
                     settled_z_s    the same along z only (the push; g1_thumb_press holds a force across it)
                     end_fz_n, end_fxy_n  F along z and across it at the end
                     lost_count     rows after the first contact without one
"""
import csv
import json
import math
import os
import sys

from plant_comparison import PLANTS, desired_force, read, settled_time, switch_time, write_side_by_side, write_table

SUMMARY = ["figure_name", "plant_name", "max_error_mm", "end_error_mm", "switch_s", "arm_moves_s", "restoring_s",
           "hand_peak_rad", "hand_end_rad", "contact_s", "hand_contact_rad", "free_force_n", "peak_force_ratio",
           "settled_s", "settled_z_s", "end_fz_n", "end_fxy_n", "lost_count"]


def load_run(run_dir):
    """(the figure rows, the arm's joints, the hand's joints) of a run; a force task's rows each with its
    sensor's contact count of that tick (force.csv) as contact_count."""
    rows = read(os.path.join(run_dir, "figure.csv"))
    with open(os.path.join(run_dir, "run.json")) as f:
        record = json.load(f)
    config, groups = record["config"]["resolved"], record["robot"]["groups"]
    sensor = config.get("force", {}).get("sensor")
    if sensor:
        with open(os.path.join(run_dir, "force.csv"), newline="") as f:
            contacts = {int(row["tick"]): int(row[f"{sensor}_contact_count"]) for row in csv.DictReader(f)}
        for row in rows:
            row["contact_count"] = contacts[int(row["tick"])]
    return rows, groups[config["controller"]["arm_group"]], groups[config["controller"]["hand_group"]]


def first(rows, condition):
    """The time of the first row that meets the condition (nan if none does)."""
    return next((row["t_s"] for row in rows if condition(row)), math.nan)


def summary_row(name, plant, rows, arm, hand):
    offset = lambda row: max(abs(row[f"q_{j}_rad"] - rows[0][f"q_{j}_rad"]) for j in hand)  # noqa: E731
    line = "fd_x_n" not in rows[0]
    values = {
        "max_error_mm": max(row["error_mm"] for row in rows) if line else math.nan,
        "end_error_mm": rows[-1]["error_mm"] if line else math.nan,
        "switch_s": first(rows, lambda row: row["alpha2_ratio"] > 0),
        "arm_moves_s": switch_time(rows, arm),
        "restoring_s": first(rows, lambda row: row["alpha3_ratio"] > 0),
        "hand_peak_rad": max(offset(row) for row in rows),
        "hand_end_rad": offset(rows[-1]),
    }
    if not line:
        touching = [index for index, row in enumerate(rows) if row["contact_count"] > 0]
        contact = touching[0] if touching else len(rows)
        force = [math.hypot(row["f_x_n"], row["f_y_n"], row["f_z_n"]) for row in rows]
        desired = desired_force(rows)
        values.update({
            "contact_s": rows[contact]["t_s"] if touching else math.nan,
            "hand_contact_rad": offset(rows[contact]) if touching else math.nan,
            "free_force_n": max(force[:contact], default=math.nan),
            "peak_force_ratio": max(force[contact:], default=math.nan) / desired,
            "settled_s": settled_time(rows, desired),
            "settled_z_s": settled_time(rows, desired, "z"),
            "end_fz_n": rows[-1]["f_z_n"],
            "end_fxy_n": math.hypot(rows[-1]["f_x_n"], rows[-1]["f_y_n"]),
            "lost_count": sum(row["contact_count"] == 0 for row in rows[contact:]),
        })
    return [name, plant] + [f"{values.get(key, math.nan):.6g}" for key in SUMMARY[2:]]


def main():
    runs_dir, out, names = sys.argv[1], sys.argv[2], sys.argv[3:]
    summary = []
    for name in names:
        runs = {plant: load_run(os.path.join(runs_dir, plant, name)) for plant in PLANTS}
        rows = {plant: run[0] for plant, run in runs.items()}
        columns = [c for c in rows["ode"][0] if c not in ("t_s", "tick")]
        write_side_by_side(os.path.join(out, f"real_{name}.csv"), name, rows, columns)
        summary += [summary_row(name, plant, *runs[plant]) for plant in PLANTS]
    write_table(os.path.join(out, "real_summary.csv"), SUMMARY, summary)
    print(f"real_figures.py: wrote {len(names)} real_*.csv and real_summary.csv to {out}")


if __name__ == "__main__":
    main()
