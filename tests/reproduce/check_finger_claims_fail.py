#!/usr/bin/python3
"""check_finger_figures.py fails on CSVs just past each limit it asserts: copies of the produced CSVs, each
doctored so that one claim misses its limit (read from the configs, as the check reads it) by a little:
a final error 1 % above ε, an iteration count one past the paper's 700 ± tolerance, q2 or z 1.5 × its
limit at one iteration, q1 still for one iteration, the plant's tip within ε one tick after the tolerance,
1.01 × Δx_max off the path, a plant joint 1.5 × its limit, one timed point not converged, and the median
ρ at each end the figures' settings assert just across zero.

Usage: check_finger_claims_fail.py CHECK_PY DIR CONFIGS
"""
import csv
import json
import math
import os
import shutil
import subprocess
import sys
import tempfile

import yaml

from check_finger_figures import describe  # beside this script: the check's own names of the readings


def doctored(directory, figure, change):
    with open(os.path.join(directory, figure), newline="") as f:
        rows = list(csv.DictReader(f))
    rows = change(rows)
    with open(os.path.join(directory, figure), "w", newline="") as f:
        writer = csv.DictWriter(f, fieldnames=list(rows[0]))
        writer.writeheader()
        writer.writerows(rows)


def fail_as_expected(check, source, cases):
    """Runs CHECK (a list: the script and its arguments after the CSV folder) on copies of the CSVs in
    `source`, one (figure, change, expected failure lines) case at a time; True if each fails as expected."""
    ok = True
    for figure, change, expected in cases:
        with tempfile.TemporaryDirectory() as tmp:
            for name in os.listdir(source):
                if name.endswith(".csv"):
                    shutil.copy(os.path.join(source, name), tmp)
            doctored(tmp, figure, change)
            run = subprocess.run([sys.executable, check[0], tmp] + check[1:], capture_output=True, text=True)
            missing = [text for text in expected if text not in run.stdout]
            passed = run.returncode == 1 and not missing
            print(f"{'ok  ' if passed else 'FAIL'} {figure} {change.__name__}: exit {run.returncode}, "
                  f"missing failures {missing}")
            ok = ok and passed
    return ok


def change(name, function):
    function.__name__ = name
    return function


def set_row(index, column, value):
    def apply(rows):
        rows[index][column] = repr(value)
        return rows
    return apply


def trace_cases(s, reading, directory):
    limits, suffix, where = s["limits"], reading["suffix"], describe(reading)
    cases = [(f"finger_fig3{suffix}.csv", change("final_error_past_epsilon", set_row(-1, "position_error_m",
                                                                                    s["epsilon_m"] * 1.01)),
              [f"FAIL MSDLS, {where}, goal on the arc: reaches the goal"]),
             (f"finger_fig3{suffix}.csv", change("q2_past_the_arc_limit", set_row(50, "ffj_dh2_rad",
                                                                                 limits["off_arc_rad"] * 1.5)),
              [f"FAIL MSDLS, {where}: on the singular arc"]),
             (f"finger_fig3{suffix}.csv", change("z_past_the_circle_limit", set_row(50, "z_m", limits["circle_m"] * 1.5)),
              [f"FAIL MSDLS, {where}: the tip stays on the circle"])]

    def q1_still(rows):
        rows[51]["ffj_dh1_rad"] = rows[50]["ffj_dh1_rad"]
        return rows
    cases.append((f"finger_fig3{suffix}.csv", change("q1_still_for_one_iteration", q1_still),
                  [f"FAIL MSDLS, {where}: q1 changes monotonically"]))
    if "iterations" in reading["reproduces"]:
        paper, ratio = limits["paper_iterations"], limits["iterations_tolerance_ratio"]
        for method, count in (("finger_fig2", math.floor(paper * (1 + ratio)) + 1),
                              ("finger_fig3", math.ceil(paper * (1 - ratio)) - 1)):
            cases.append((f"{method}{suffix}.csv", change(f"{count}_iterations", set_row(-1, "iteration", count)),
                          [f"FAIL {where}", f"i ≃ {paper} for both methods"]))
    return cases


def run_cases(s, directory, configs):
    limits, cases = s["limits"], []
    for n, name in ((2, "switched"), (3, "MSDLS")):
        with open(os.path.join(directory, f"finger_fig{n}.csv"), newline="") as f:
            count = int(list(csv.DictReader(f))[-1]["iteration"])
        with open(os.path.join(configs, f"finger_fig{n}.yaml")) as f:
            dx_max = yaml.safe_load(f)["controller"]["max_step"]
        late = math.floor(count * (1 + limits["run_ticks_tolerance_ratio"])) + 1

        def reached_late(rows, late=late):
            for row in rows:
                if int(float(row["tick"])) < late:
                    row["error_mm"] = repr(max(float(row["error_mm"]), s["epsilon_m"] * 1e3 * 1.01))
            return rows

        def off_path(rows, dx_max=dx_max):
            rows[100]["x_z_m"] = repr(float(rows[100]["x_z_m"]) + dx_max * 1.01)
            return rows
        cases += [(f"finger_fig{n}_run.csv", change(f"within_epsilon_at_tick_{late}", reached_late),
                   [f"FAIL {name} through the plant: the measured tip within ε"]),
                  (f"finger_fig{n}_run.csv", change("off_the_path_by_1.01_dx_max", off_path),
                   [f"FAIL {name} through the plant: the measured tip stays on the trace's path"]),
                  (f"finger_fig{n}_run.csv", change("q3_past_its_limit", set_row(200, "q_ffj_dh3_rad",
                                                                                limits["run_off_arc_rad"] * 1.5)),
                   [f"FAIL {name} through the plant: only q1 moves"])]
    return cases


def timing_cases(name, t, readings):
    cases = []
    for reading in readings:
        csv_name = f"{name}{reading['suffix']}.csv"
        for goal, goal_name in (("", "on the arc"), ("_inside", "inside")):
            where = f"{name}, {describe(reading)}"
            cases.append((csv_name, change(f"one_point{goal}_not_converged", set_row(0, f"converged{goal}", 0)),
                          [f"FAIL {where}", f"goal {goal_name}: all"]))
            for end, sign in t["shows"].get(reading["suffix"] + goal, {}).items():
                def across(rows, end=end, sign=sign, goal=goal):
                    for row in rows:
                        x = float(row[t["sweep_column"]])
                        if (x <= t["small_end"]) if end == "small" else (x >= t["large_end"]):
                            row[f"rho{goal}_pct"] = "-0.01" if sign == "+" else "0.01"
                    return rows
                cases.append((csv_name, change(f"rho{goal}_just_across_zero_at_the_{end}_end", across),
                              [f"FAIL {where}", f"goal {goal_name}: ρ {'>' if sign == '+' else '<'} 0 at the {end} end"]))
    return cases


def main():
    check, directory, configs = sys.argv[1], sys.argv[2], sys.argv[3]
    with open(os.path.join(configs, "figures", "finger_fig2_3.json")) as f:
        s = json.load(f)["settings"]
    cases = [case for reading in s["readings"] for case in trace_cases(s, reading, directory)]
    cases += run_cases(s, directory, configs)
    for name, spec in (("finger_fig4_5", "finger_fig4_5.json"), ("finger_fig6", "finger_fig6.json")):
        with open(os.path.join(configs, "figures", spec)) as f:
            cases += timing_cases(name, json.load(f)["settings"], s["readings"])
    return 0 if fail_as_expected([check, configs], directory, cases) else 1


if __name__ == "__main__":
    sys.exit(main())
