#!/usr/bin/python3
"""The finger paper's claims (Bensalah et al., §V), checked on the CSVs that tools/finger_figures.sh wrote.

Every setting and limit comes from the configs: the figures' settings in configs/figures/finger_fig2_3.json
(seed, goal, Δx_max, ε, the readings of eq. 7 and the claims' limits), finger_fig4_5.json and finger_fig6.json
(the limits of Figs. 4-6 and which series reproduce which claim), configs/finger_fig2.yaml, finger_fig3.yaml
(the plant runs' Δx_max). A claim of the paper is asserted ("ok" / "FAIL") for the readings and goals its
settings list as reproducing it; for the others the check prints "not reproduced: ..." (or "reproduced,
unexpectedly: ...") and does not fail, so that the output says plainly what the run does not reproduce.

Figs. 2-3, per reading (suffix S: finger_fig2S.csv switched, finger_fig3S.csv MSDLS): both reach the goal
(final error <= ε); the paper's "i ≃ 700" for both methods; MSDLS stays on the singular arc (only q1
changes, monotonically; the tip on its circle in z = 0). The same two solves through the ODE plant
(finger_fig2_run.csv, finger_fig3_run.csv: handarm-run configs/finger_fig2.yaml, _fig3.yaml): within ε
after the trace's iterations (within a tolerance: the servos lag a few ticks), on the trace's path (within
Δx_max), only q1 moves.
Figs. 4-6, per reading and goal: every timed solve converged; the sign of ρ = (t_MSDLS − t_switched) / t_MSDLS
where the figure shows it with a large margin (the median over the small and over the large end of the
sweep); the paper's claims: ρ > 0 for small Δx_max, ρ changes sign near 15 mm (Figs. 4-5), ρ < 0 for small ε
and ρ ≈ 10 % from ε ≈ 0.08 mm (Fig. 6).

Usage: check_finger_figures.py DIR CONFIGS; exit 1 with the failed claims listed.
"""
import csv
import json
import math
import os
import statistics
import sys

import numpy
import yaml

from claims import claim, failures  # tests/reproduce/claims.py, beside this script

JOINTS = ["ffj_dh1_rad", "ffj_dh2_rad", "ffj_dh3_rad", "ffj_dh4_rad"]
TRACE_COLUMNS = ["iteration", "x_m", "y_m", "z_m", "position_error_m"] + JOINTS
METHODS = ((2, "switched"), (3, "MSDLS"))
GOALS = (("", "on the arc"), ("_inside", "inside"))


def read(path, required):
    with open(path, newline="") as f:
        reader = csv.DictReader(f)
        missing = [c for c in required if c not in reader.fieldnames]
        if missing:
            sys.exit(f"{path}: missing columns {missing} (header: {reader.fieldnames})")
        return [{k: float(v) for k, v in row.items()} for row in reader]


def settings(configs, name):
    with open(os.path.join(configs, "figures", name)) as f:
        return json.load(f)["settings"]


def paper_claim(reproduced, ok, text):
    """A claim of the paper: asserted where the settings say the run reproduces it, else reported."""
    if reproduced:
        claim(ok, text)
    elif ok:
        print(f"reproduced, unexpectedly: {text}")
    else:
        print(f"not reproduced: {text}")


def describe(reading):
    evaluation = "every iteration" if reading["increment_evaluation"] == "every_iteration" else "once before the loop"
    return f"reading '{reading['suffix'] or 'default'}' (Δq_max = {reading['max_joint_step_rad']:.4g} rad, " \
           f"eq. 7 {evaluation})"


def distance_to_polyline(points, path):
    """The largest distance of the points from the segments joining the path's points."""
    a, b, p = numpy.array(path[:-1]), numpy.array(path[1:]), numpy.array(points)
    ab = b - a
    length2 = numpy.maximum((ab * ab).sum(axis=1), 1e-300)
    t = numpy.clip(((p[:, None, :] - a[None]) * ab[None]).sum(axis=2) / length2, 0.0, 1.0)
    nearest = a[None] + t[:, :, None] * ab[None]
    return float(numpy.linalg.norm(p[:, None, :] - nearest, axis=2).min(axis=1).max())


def check_traces(directory, s, reading):
    """Figs. 2-3 for one reading of eq. 7; returns {method: (trace, iterations)} towards the paper's goal."""
    limits, where = s["limits"], describe(reading)
    epsilon, paper = s["epsilon_m"], limits["paper_iterations"]
    result = {}
    for n, name in METHODS:
        for goal, goal_name in GOALS:
            trace = read(f"{directory}/finger_fig{n}{reading['suffix']}{goal}.csv", TRACE_COLUMNS)
            count = int(trace[-1]["iteration"])
            claim(trace[-1]["position_error_m"] <= epsilon,
                  f"{name}, {where}, goal {goal_name}: reaches the goal in {count} iterations, final error "
                  f"{trace[-1]['position_error_m'] * 1e3:.2e} mm <= ε = {epsilon * 1e3:g} mm")
            if goal == "":
                result[name] = (trace, count)
                print(f"info {name}, {where}: starts {trace[0]['position_error_m'] * 1e3:.4f} mm from the goal "
                      "(paper: 181.5291 mm; our goal is chosen to give it)")
    counts = {name: count for name, (_, count) in result.items()}
    paper_claim("iterations" in reading["reproduces"],
                all(abs(c - paper) <= limits["iterations_tolerance_ratio"] * paper for c in counts.values()),
                f"{where}: i ≃ {paper} for both methods (within {limits['iterations_tolerance_ratio']:.0%}): "
                f"switched {counts['switched']}, MSDLS {counts['MSDLS']}")
    ms = result["MSDLS"][0]
    off_arc = max(abs(r[j]) for r in ms for j in JOINTS[1:])
    claim(off_arc <= limits["off_arc_rad"],
          f"MSDLS, {where}: on the singular arc, max |q2|, |q3|, |q4| = {off_arc:.1e} rad "
          f"(limit {limits['off_arc_rad']:g})")
    q1 = [r[JOINTS[0]] for r in ms]
    claim(all(b > a for a, b in zip(q1, q1[1:])),
          f"MSDLS, {where}: q1 changes monotonically from {q1[0]:g} to {q1[-1]:.5f} rad")
    r0 = math.hypot(ms[0]["x_m"], ms[0]["y_m"])
    spread = max(max(abs(math.hypot(r["x_m"], r["y_m"]) - r0), abs(r["z_m"])) for r in ms)
    claim(spread <= limits["circle_m"], f"MSDLS, {where}: the tip stays on the circle of radius {r0 * 1e3:.3f} mm "
                                        f"in z = 0 (within {spread:.1e} m, limit {limits['circle_m']:g})")
    return result


def check_runs(directory, configs, s, traces):
    """Figs. 2-3 through handarm-run: the plant's measured tip and joints, one solver step per tick."""
    limits, epsilon = s["limits"], s["epsilon_m"]
    columns = ["tick", "x_x_m", "x_y_m", "x_z_m", "error_mm"] + ["q_" + j for j in JOINTS]
    for n, name in METHODS:
        with open(os.path.join(configs, f"finger_fig{n}.yaml")) as f:
            dx_max = yaml.safe_load(f)["controller"]["max_step"]
        trace, count = traces[name]
        run = read(f"{directory}/finger_fig{n}_run.csv", columns)
        reached = next((int(r["tick"]) for r in run if r["error_mm"] * 1e-3 <= epsilon), None)
        tolerance = limits["run_ticks_tolerance_ratio"]
        claim(reached is not None and abs(reached - count) <= tolerance * count,
              f"{name} through the plant: the measured tip within ε after {reached} ticks "
              f"(the iteration trace: {count}; limit {tolerance:.0%})")
        path = [(t["x_m"], t["y_m"], t["z_m"]) for t in trace]
        apart = distance_to_polyline([(r["x_x_m"], r["x_y_m"], r["x_z_m"]) for r in run], path)
        claim(apart <= dx_max, f"{name} through the plant: the measured tip stays on the trace's path "
                               f"({apart * 1e3:.2e} mm off, limit Δx_max = {dx_max * 1e3:g} mm)")
        last_step = next((i for i, r in enumerate(run) if r["error_mm"] < dx_max * 1e3), None)
        if last_step is not None:
            print(f"info {name} through the plant: when the steps stop the servos carry the tip up to "
                  f"{max(r['error_mm'] for r in run[last_step + 1:]):.3f} mm past the goal, then settle")
        off_arc = max(abs(r["q_" + j]) for r in run for j in JOINTS[1:])
        claim(off_arc <= limits["run_off_arc_rad"],
              f"{name} through the plant: only q1 moves (max |q2|, |q3|, |q4| = {off_arc:.1e} rad, "
              f"limit {limits['run_off_arc_rad']:g})")


def sign_changes(sweep, rho):
    """Where ρ changes sign: the sweep intervals [a, b] across which its running median of three does (a single
    point thrown by the machine's load does not count as a crossover)."""
    smooth = [statistics.median(rho[max(0, i - 1):i + 2]) for i in range(len(rho))]
    return [(a, b) for (a, ra), (b, rb) in zip(zip(sweep, smooth), zip(sweep[1:], smooth[1:])) if (ra > 0) != (rb > 0)]


def check_timing(directory, name, s, readings):
    """Figs. 4-6 (name: finger_fig4_5 or finger_fig6) for each reading and goal."""
    sweep_column, small, large = s["sweep_column"], s["small_end"], s["large_end"]
    for reading in readings:
        rows = read(f"{directory}/{name}{reading['suffix']}.csv", [sweep_column])
        sweep = [r[sweep_column] for r in rows]
        for goal, goal_name in GOALS:
            series = f"{reading['suffix']}{goal}"
            where = f"{name}, {describe(reading)}, goal {goal_name}"
            columns = [f"t_msdls{goal}_us", f"t_switched{goal}_us", f"rho{goal}_pct", f"converged{goal}",
                       f"iterations_msdls{goal}", f"iterations_switched{goal}"]
            rows = read(f"{directory}/{name}{reading['suffix']}.csv", [sweep_column] + columns)
            claim(rows and all(r[columns[3]] == 1 and r[columns[0]] > 0 and r[columns[1]] > 0 for r in rows),
                  f"{where}: all {len(rows)} timed points converged")
            rho = [r[columns[2]] for r in rows]
            low = statistics.median(p for x, p in zip(sweep, rho) if x <= small)
            high = statistics.median(p for x, p in zip(sweep, rho) if x >= large)
            changes = sign_changes(sweep, rho)
            print(f"info {where}: ρ from {rho[0]:+.0f} % to {rho[-1]:+.0f} %, changes sign "
                  + (", ".join(f"between {a:g} and {b:g}" for a, b in changes) or "nowhere"))
            c = s["overhead_us"]  # a fixed cost per iteration, as an interpreter adds
            padded = [(r[columns[0]] + c * r[columns[4]] - r[columns[1]] - c * r[columns[5]])
                      / (r[columns[0]] + c * r[columns[4]]) * 100 for r in rows]
            print(f"info {where}: with {c:g} µs more per iteration ρ would be {min(padded):+.1f} to {max(padded):+.1f} %; "
                  f"the switched method takes more iterations at {sum(r[columns[5]] > r[columns[4]] for r in rows)} "
                  f"of {len(rows)} points (only there can such a cost turn a positive ρ negative)")
            shown = s["shows"].get(series)
            if shown:  # what the figure shows, where the margin is large
                for end, median, limit in (("small", low, small), ("large", high, large)):
                    if end in shown:
                        positive = shown[end] == "+"
                        claim(median > 0 if positive else median < 0,
                              f"{where}: ρ {'>' if positive else '<'} 0 at the {end} end ({sweep_column} "
                              f"{'<=' if end == 'small' else '>='} {limit:g}: median {median:+.1f} %)")
            for paper in s["paper"]:
                reproduced = series in paper["reproduced_by"]
                if paper["kind"] == "sign_small":
                    ok = low > 0 if paper["sign"] == "+" else low < 0
                    text = f"{paper['text']}: median ρ {low:+.1f} % for {sweep_column} <= {small:g}"
                elif paper["kind"] == "crossover":
                    at, ratio = paper["at"], paper["tolerance_ratio"]
                    ok = any(a <= at * (1 + ratio) and b >= at / (1 + ratio) for a, b in changes)
                    text = (f"{paper['text']} (a sign change of its running median of three within {at / (1 + ratio):.3g}-{at * (1 + ratio):.3g}): "
                            + (", ".join(f"between {a:g} and {b:g}" for a, b in changes) or "none"))
                else:  # "level": ρ near a value from a point on
                    values = [p for x, p in zip(sweep, rho) if x >= paper["from"]]
                    level = statistics.median(values)
                    ok = abs(level - paper["pct"]) <= paper["tolerance_pct"]
                    text = (f"{paper['text']} (within ±{paper['tolerance_pct']:g}): median ρ {level:+.1f} % for "
                            f"{sweep_column} >= {paper['from']:g}")
                paper_claim(reproduced, ok, f"{where}: {text}")


def main():
    if len(sys.argv) != 3:
        sys.exit(__doc__.split("\n\n")[-1])
    directory, configs = sys.argv[1], sys.argv[2]
    s = settings(configs, "finger_fig2_3.json")
    for reading in s["readings"]:
        traces = check_traces(directory, s, reading)
        if reading["suffix"] == "":
            check_runs(directory, configs, s, traces)
    for name, spec in (("finger_fig4_5", "finger_fig4_5.json"), ("finger_fig6", "finger_fig6.json")):
        check_timing(directory, name, settings(configs, spec), s["readings"])
    if failures:
        print(f"{len(failures)} claim(s) failed", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
