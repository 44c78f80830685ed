#!/usr/bin/python3
"""The finger paper's claims (Bensalah et al., §V), asserted on the CSVs that tools/finger_figures.sh wrote.

Figs. 2-3 (switched, MSDLS; Δx_max = 1 mm): both start 181.5291 mm from the goal and reach it; their paths
and iteration counts are similar; MSDLS stays on the singular arc (only q1 changes). The paper's "i ≃ 700"
is compared, not asserted: on the arc a step advances the tip by the tangential part of the 1 mm step
towards the goal, which predicts the count from the geometry, and that prediction is asserted.
The same two solves closed through the ODE plant by handarm-run (configs/finger_fig2.yaml, _fig3.yaml;
finger_fig2_run.csv, finger_fig3_run.csv, one solver step per tick, the measured joints): both reach the
goal, within 5 % of the trace's iterations (the servos lag a few ticks); the measured tip stays on the
trace's path (within Δx_max) and, for both, only q1 moves.
Figs. 4-6: every timed solve converged, for both goals (the times are measurements, not asserted).

Usage: check_finger_figures.py DIR [--max-step M] [--tol E]; exit 1 with the failed claims listed.
"""
import argparse
import csv
import math
import sys

from claims import claim, failures  # tests/reproduce/claims.py, beside this script

JOINTS = ["ffj_dh1_rad", "ffj_dh2_rad", "ffj_dh3_rad", "ffj_dh4_rad"]
TRACE_COLUMNS = ["iteration", "x_m", "y_m", "z_m", "position_error_m"] + JOINTS
PAPER_DISTANCE_M = 0.1815291  # §V: the initial distance to the goal
PAPER_ITERATIONS = 700        # §V: "i ≃ 700"


def read(path, required):
    with open(path, newline="") as f:
        reader = csv.DictReader(f)
        missing = [c for c in required if c not in reader.fieldnames]
        if missing:
            sys.exit(f"{path}: missing columns {missing} (header: {reader.fieldnames})")
        return [{k: float(v) for k, v in row.items()} for row in reader]


def radius(row):
    return math.hypot(row["x_m"], row["y_m"])


def arc_iterations(trace, dx_max):
    """Steps of a tip that follows the circle through start and end by the tangential part of a Δx_max
    step along the chord to the end: the chord meets the tangent at half the remaining central angle φ,
    so ds = R dφ = Δx_max cos(φ/2) per step and n = 2R/Δx_max · ln(sec(Φ/2) + tan(Φ/2))."""
    r = radius(trace[0])
    start = math.atan2(trace[0]["y_m"], trace[0]["x_m"])
    end = math.atan2(trace[-1]["y_m"], trace[-1]["x_m"])
    half = abs(math.remainder(end - start, 2 * math.pi)) / 2
    return 2 * r / dx_max * math.log(1 / math.cos(half) + math.tan(half))


def distance_to_path(point, path):
    return min(math.dist(point, other) for other in path)


def distance_to_polyline(point, path):
    """The distance from point to the segments joining the path's points."""
    best = math.inf
    for a, b in zip(path, path[1:]):
        ab = [y - x for x, y in zip(a, b)]
        length2 = sum(c * c for c in ab)
        t = 0.0 if length2 == 0 else max(0.0, min(1.0, sum((p - x) * c for p, x, c in zip(point, a, ab)) / length2))
        best = min(best, math.dist(point, [x + t * c for x, c in zip(a, ab)]))
    return best


def check_runs(directory, traces, counts, dx_max, tol):
    """Figs. 2-3 through handarm-run: the plant's measured tip and joints, one solver step per tick."""
    columns = ["tick", "x_x_m", "x_y_m", "x_z_m", "error_mm"] + ["q_" + j for j in JOINTS]
    for (n, name), trace in zip(((2, "switched"), (3, "MSDLS")), traces.values()):
        run = read(f"{directory}/finger_fig{n}_run.csv", columns)
        reached = next((int(r["tick"]) for r in run if r["error_mm"] * 1e-3 <= tol), None)
        claim(reached is not None and abs(reached - counts[name]) <= 0.05 * counts[name],
              f"{name} through the plant: the measured tip within ε after {reached} ticks "
              f"(the iteration trace: {counts[name]}; limit 5 %)")
        path = [(t["x_m"], t["y_m"], t["z_m"]) for t in trace]
        apart = max(distance_to_polyline((r["x_x_m"], r["x_y_m"], r["x_z_m"]), path) for r in run)
        claim(apart <= dx_max, f"{name} through the plant: the measured tip stays on the trace's path "
                               f"({apart * 1e3:.2e} mm off, limit Δx_max)")
        last_step = next((i for i, r in enumerate(run) if r["error_mm"] < 1.0), None)  # the last 1 mm step
        if last_step is not None:
            print(f"info {name} through the plant: when the steps stop the servos carry the tip up to "
                  f"{max(r['error_mm'] for r in run[last_step + 1:]):.3f} mm past the goal, then settle")
        off_arc = max(abs(r["q_" + j]) for r in run for j in JOINTS[1:])
        claim(off_arc <= 1e-6, f"{name} through the plant: only q1 moves (max |q2|, |q3|, |q4| = {off_arc:.1e} rad)")


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("dir")
    parser.add_argument("--max-step", type=float, default=1e-3, help="Δx_max of Figs. 2-3 (m)")
    parser.add_argument("--tol", type=float, default=8e-5, help="convergence threshold ε (m)")
    args = parser.parse_args()

    traces = {name: read(f"{args.dir}/finger_fig{n}.csv", TRACE_COLUMNS) for n, name in ((2, "switched"), (3, "MSDLS"))}
    counts = {}
    for name, trace in traces.items():
        counts[name] = int(trace[-1]["iteration"])
        claim(abs(trace[0]["position_error_m"] - PAPER_DISTANCE_M) < 5e-7,
              f"{name}: starts {trace[0]['position_error_m'] * 1e3:.4f} mm from the goal (paper: 181.5291 mm)")
        claim(trace[-1]["position_error_m"] <= args.tol,
              f"{name}: reaches the goal in {counts[name]} iterations, final error "
              f"{trace[-1]['position_error_m'] * 1e3:.2e} mm <= ε = {args.tol * 1e3:g} mm")

    sw, ms = traces["switched"], traces["MSDLS"]
    claim(abs(counts["switched"] - counts["MSDLS"]) <= 0.05 * max(counts.values()),
          f"similar iteration counts: switched {counts['switched']}, MSDLS {counts['MSDLS']}")
    path = {name: [(r["x_m"], r["y_m"], r["z_m"]) for r in t] for name, t in traces.items()}
    apart = max(max(distance_to_path(p, path["MSDLS"]) for p in path["switched"]),
                max(distance_to_path(p, path["switched"]) for p in path["MSDLS"]))
    claim(apart <= args.max_step / 2, f"similar paths: at most {apart * 1e3:.2e} mm apart (<= Δx_max / 2)")

    off_arc = max(abs(r[j]) for r in ms for j in JOINTS[1:])
    claim(off_arc <= 1e-9, f"MSDLS on the singular arc: max |q2|, |q3|, |q4| = {off_arc:.1e} rad")
    q1 = [r[JOINTS[0]] for r in ms]
    claim(all(b > a for a, b in zip(q1, q1[1:])),
          f"MSDLS: only q1 changes, monotonically from {q1[0]:g} to {q1[-1]:.5f} rad")
    r0 = radius(ms[0])
    spread = max(max(abs(radius(r) - r0), abs(r["z_m"])) for r in ms)
    claim(spread <= 1e-9, f"MSDLS: the tip stays on the circle of radius {r0 * 1e3:.3f} mm in z = 0 (within {spread:.1e} m)")

    for name, trace in traces.items():
        predicted = arc_iterations(trace, args.max_step)
        claim(abs(counts[name] - predicted) <= 0.01 * predicted + 2,
              f"{name}: {counts[name]} iterations, the arc-following prediction is {predicted:.1f}")
    print(f"note: the paper reports i ≃ {PAPER_ITERATIONS}; ours is {counts['MSDLS']} "
          f"({counts['MSDLS'] / PAPER_ITERATIONS:.2f} of it)")
    check_runs(args.dir, traces, counts, args.max_step, args.tol)

    for figure, sweep in (("finger_fig4_5", "dx_max_mm"), ("finger_fig6", "epsilon_mm")):
        for goal in ("", "_inside"):
            columns = [f"t_msdls{goal}_us", f"t_switched{goal}_us", f"rho{goal}_pct", f"converged{goal}"]
            rows = read(f"{args.dir}/{figure}.csv", [sweep] + columns)
            claim(rows and all(r[columns[3]] == 1 and r[columns[0]] > 0 and r[columns[1]] > 0 for r in rows),
                  f"{figure}: all {len(rows)} timed points converged (goal {goal[1:] or 'on the arc'})")

    if failures:
        print(f"{len(failures)} claim(s) failed", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
