#!/usr/bin/python3
"""The memo's figures on both plants side by side (tools/plant_comparison.sh runs them).

  tools/plant_comparison.py ODE_DIR KINEMATIC_DIR OUT_DIR

ODE_DIR holds the ODE plant's figure CSVs (tools/memo_figures.sh: memo_fig7.csv, memo_fig8.csv,
memo_fig9_10.csv, memo_fig11_13.csv), KINEMATIC_DIR one run folder per config run with plant.type kinematic
(memo_fig7, planar_line, memo_fig9, default). Writes to OUT_DIR:
  plants_<figure>.csv   t_s, then each compared column of the figure twice, <what>_ode_<unit> and
                        <what>_kinematic_<unit> (configs/figures/plants_memo.json plots them)
  plants_summary.csv    per figure and plant: the largest tracking error, the force peak over |F_d|, the switch
                        time (the first row where an arm joint has left q0 by more than 1 mrad) and the contact
                        time (|F| > 10 % of |F_d|) and the time from which |F - F_d| stays below 2 % of |F_d|
tools/real_figures.py imports its helpers (the side-by-side CSV, the switch and settling times).
"""
import csv
import math
import os
import sys

# figure name, ODE figure CSV, kinematic run folder, arm joints (the rest are the hand's), compared columns
FIGURES = [
    ("memo_fig7", "memo_fig7.csv", "memo_fig7", ["joint1", "joint2"], ["error_mm", "q_joint1_rad", "q_joint3_rad"]),
    ("memo_fig8", "memo_fig8.csv", "planar_line", ["joint1", "joint2"], ["error_mm", "q_joint1_rad", "q_joint3_rad"]),
    ("memo_fig9_10", "memo_fig9_10.csv", "memo_fig9", ["joint1", "joint2"],
     ["error_mm", "q_joint1_rad", "q_joint3_rad", "f_x_n", "f_y_n"]),
    ("memo_fig11_13", "memo_fig11_13.csv", "default", ["joint1", "joint2", "joint3", "joint4", "joint5", "joint6"],
     ["error_mm", "q_joint1_rad", "q_f1_joint3_rad"]),
]
PLANTS = ["ode", "kinematic"]
LEFT_Q0 = 1e-3  # rad: an arm joint further than this from q0 has started to move
CONTACT_SHARE = 0.1  # of |F_d|: the tip touches
SETTLED_SHARE = 0.02  # of |F_d|: the force has settled
SUMMARY = ["figure_name", "plant_name", "max_error_mm", "peak_force_ratio", "switch_s", "contact_s", "settled_s"]


def read(path):
    with open(path, newline="") as f:
        return [{key: float(value) for key, value in row.items()} for row in csv.DictReader(f)]


def split_unit(column):
    """("error", "mm") from error_mm, ("qd_joint1", "rad_s") from qd_joint1_rad_s: the unit is the last part, or
    the last two for rad_s."""
    if column.endswith("_rad_s"):
        return column[:-len("_rad_s")], "rad_s"
    what, _, unit = column.rpartition("_")
    return what, unit


def switch_time(rows, arm):
    q0 = rows[0]
    moved = (row for row in rows if any(abs(row[f"q_{j}_rad"] - q0[f"q_{j}_rad"]) > LEFT_Q0 for j in arm))
    return next((row["t_s"] for row in moved), math.nan)


def desired_force(rows):
    """|F_d| once ramped: its largest value over the rows."""
    return max(math.hypot(row["fd_x_n"], row["fd_y_n"], row["fd_z_n"]) for row in rows)


def settled_time(rows, desired, axes="xyz"):
    """The time from which |F - F_d| (along the axes) stays below SETTLED_SHARE of |F_d| to the last row (nan if
    it never does)."""
    settled = math.nan
    for row in reversed(rows):
        error = math.dist([row[f"f_{a}_n"] for a in axes], [row[f"fd_{a}_n"] for a in axes])
        if error >= SETTLED_SHARE * desired:
            break
        settled = row["t_s"]
    return settled


def force_summary(rows):
    """(peak |F| / |F_d|, contact time, settling time) over the rows, all nan without a desired force."""
    if "fd_x_n" not in rows[0]:
        return math.nan, math.nan, math.nan
    desired = desired_force(rows)
    force = [math.hypot(row["f_x_n"], row["f_y_n"], row["f_z_n"]) for row in rows]
    contact = next((row["t_s"] for row, f in zip(rows, force) if f > CONTACT_SHARE * desired), math.nan)
    return max(force) / desired, contact, settled_time(rows, desired)


def write_side_by_side(path, name, runs, columns, variants=PLANTS):
    """path: t_s, then each of the columns once per variant, <what>_<variant>_<unit> (<what>_ode_<unit> and
    <what>_kinematic_<unit> for the two plants), from runs = {variant: rows}, the variants' tables of one figure
    (they must have the same ticks)."""
    if any([row["t_s"] for row in runs[v]] != [row["t_s"] for row in runs[variants[0]]] for v in variants):
        sys.exit(f"{os.path.basename(sys.argv[0])}: {name}: the {' and '.join(variants)} figure tables have other "
                 "ticks")
    header = ["t_s"] + [f"{what}_{v}_{unit}" for what, unit in map(split_unit, columns) for v in variants]
    with open(path, "w", newline="") as f:
        writer = csv.writer(f)
        writer.writerow(header)
        for ticks in zip(*(runs[v] for v in variants)):
            writer.writerow([f"{ticks[0]['t_s']:.6g}"] + [f"{row[c]:.9g}" for c in columns for row in ticks])


def summary_row(figure, plant, rows, arm):
    peak, contact, settled = force_summary(rows)
    values = [max(row["error_mm"] for row in rows), peak, switch_time(rows, arm), contact, settled]
    return [figure, plant] + [f"{value:.6g}" for value in values]


def write_table(path, header, rows):
    """A CSV file of a header row and rows (the summaries of this script and real_figures.py)."""
    with open(path, "w", newline="") as f:
        writer = csv.writer(f)
        writer.writerow(header)
        writer.writerows(rows)


def main():
    ode_dir, kinematic_dir, out = sys.argv[1:4]
    summary = []
    for figure, ode_csv, run, arm, columns in FIGURES:
        runs = {"ode": read(os.path.join(ode_dir, ode_csv)),
                "kinematic": read(os.path.join(kinematic_dir, run, "figure.csv"))}
        write_side_by_side(os.path.join(out, f"plants_{figure}.csv"), figure, runs, columns)
        summary += [summary_row(figure, plant, runs[plant], arm) for plant in PLANTS]
    write_table(os.path.join(out, "plants_summary.csv"), SUMMARY, summary)
    print(f"plant_comparison.py: wrote {len(FIGURES)} plants_*.csv and plants_summary.csv to {out}")


if __name__ == "__main__":
    main()
