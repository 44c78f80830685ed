#!/usr/bin/python3
"""How cost grows: one control step and one IK solve against the number of joints (bench_scaling's JSON),
and a run's wall time against its length (handarm-run --inproc on configs/planar_line.yaml at a 1 kHz tick,
1,000 to 100,000 ticks). Writes build/bench/scaling.md (the section tools/bench_report.py puts in
bench/RESULTS.md), build/bench/scaling_runs.tsv and docs/figures/scaling.png (log-log).

    /usr/bin/python3 tools/scaling.py [BENCH_DIR]    (default build/bench; run by tools/bench.sh)
"""
import json
import re
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

REPO = Path(__file__).resolve().parent.parent
TICKS = (1000, 3000, 10000, 30000, 100000)
REPEATS = 3


def config_for(ticks, folder):
    """planar_line.yaml at a 1 kHz tick for `ticks` ticks (the robot path made absolute)."""
    text = (REPO / "configs" / "planar_line.yaml").read_text()
    text = text.replace("robot: robots/", f"robot: {REPO}/configs/robots/")
    text = re.sub(r"(\ncontroller:\n(?:  .*\n)*?)  period: [0-9.]+", r"\g<1>  period: 0.001", text)
    text = re.sub(r"(\nrun:\n(?:  .*\n)*?)  duration: [0-9.]+", rf"\g<1>  duration: {ticks / 1000:g}", text + "\n")
    path = folder / f"planar_line-{ticks}.yaml"
    path.write_text(text)
    return path


def run_walls(bin_dir):
    """Median wall seconds of REPEATS in-process runs per length."""
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp)
        for ticks in TICKS:
            config = config_for(ticks, folder)
            walls = []
            for repeat in range(REPEATS):
                out = folder / f"run-{ticks}-{repeat}"
                begin = time.monotonic()
                subprocess.run([str(bin_dir / "handarm-run"), str(config), "--inproc", "--output", str(out)],
                               check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
                walls.append(time.monotonic() - begin)
            rows.append((ticks, statistics.median(walls)))
    return rows


def joints_rows(bench_dir):
    data = json.loads((bench_dir / "bench_scaling.json").read_text())
    step, solve = {}, {}
    for b in data["benchmarks"]:
        kind, robot = b["name"].split("/")[1:3]
        if kind == "control_step":
            step[robot] = (int(b["joints"]), b["cpu_time"] * {"ns": 1e-3, "us": 1.0, "ms": 1e3}[b["time_unit"]])
        else:
            solve[robot] = (b["median_us"], b["p95_us"], b["solve_rate_pct"])
    return sorted(((step[r][0], r, step[r][1]) + solve[r] for r in step if r in solve))


def main():
    bench_dir = Path(sys.argv[1] if len(sys.argv) > 1 else REPO / "build" / "bench")
    joints = joints_rows(bench_dir)
    runs = run_walls(REPO / "build" / "bin")
    (bench_dir / "scaling_runs.tsv").write_text("ticks\twall_s\n" + "".join(f"{t}\t{w:.4f}\n" for t, w in runs))

    lines = ["## How cost grows", "",
             "Against the number of joints (`bench_scaling`): one control period (`ik::ControlStep`, the dls controller "
             "on the 6-D pose of the tip: forward kinematics, error, Jacobian, step, integration; CPU time) and one "
             "default IK solve (`solve(task, target, q)` with no options, 200 random in-limit poses from random starts; "
             "wall time). The 30- and 60-joint robots are synthetic 1 m chains (`tools/gen_robots.py --chain N`).", "",
             "| joints | robot | control step (us) | IK solve median (us) | p95 (us) | solved (%) |",
             "|---|---|---|---|---|---|"]
    for n, robot, step_us, median, p95, rate in joints:
        lines.append(f"| {n} | {robot} | {step_us:.2f} | {median:.1f} | {p95:.1f} | {rate:.1f} |")
    step_ratio = joints[-1][2] / joints[0][2]
    lines += ["", f"The control step grows {step_ratio:.1f}x from {joints[0][0]} to {joints[-1][0]} joints: about "
              "linearly (forward kinematics and the 6 x N Jacobian are O(N); the dls step solves a 6 x 6 system "
              "whatever N). The IK solve depends more on the robot's geometry than on N: a redundant chain has many "
              "solutions, so fewer restarts."]
    lines += ["", "Against the run's length: `handarm-run --inproc` on `configs/planar_line.yaml` at a 1 kHz tick "
              f"(whole command, median of {REPEATS}).", "",
              "| ticks | wall (s) | ticks/s |", "|---|---|---|"]
    for ticks, wall in runs:
        lines.append(f"| {ticks:,} | {wall:.3f} | {ticks / wall:,.0f} |")
    first, last = runs[0], runs[-1]
    lines += ["", f"From {first[0]:,} to {last[0]:,} ticks the wall time grows {last[1] / first[1]:.1f}x "
              f"for {last[0] / first[0]:.0f}x the ticks: start-up dominates short runs, and after it the cost per tick "
              "is constant (an hour at 1 kHz, 3.6 million ticks, takes about "
              f"{3.6e6 * (last[1] - runs[-2][1]) / (last[0] - runs[-2][0]) / 60:.0f} min in process).",
              "", "![scaling](../docs/figures/scaling.png)", ""]
    (bench_dir / "scaling.md").write_text("\n".join(lines) + "\n")

    fig, (left, right) = plt.subplots(1, 2, figsize=(10, 4))
    n = [row[0] for row in joints]
    left.loglog(n, [row[2] for row in joints], "o-", label="control step (CPU)")
    left.loglog(n, [row[3] for row in joints], "s-", label="IK solve, median (wall)")
    left.loglog(n, [row[4] for row in joints], "^--", label="IK solve, p95 (wall)")
    left.set_xlabel("joints")
    left.set_ylabel("us")
    left.set_xticks(n, [str(x) for x in n])
    left.legend()
    left.grid(True, which="both", alpha=0.3)
    right.loglog([r[0] for r in runs], [r[1] for r in runs], "o-", label="handarm-run --inproc, planar_line")
    right.set_xlabel("ticks (1 kHz)")
    right.set_ylabel("wall time (s)")
    right.legend()
    right.grid(True, which="both", alpha=0.3)
    fig.tight_layout()
    figure = REPO / "docs" / "figures" / "scaling.png"
    fig.savefig(figure, dpi=100)
    print(f"scaling: wrote {bench_dir / 'scaling.md'} and {figure.relative_to(REPO)}")


if __name__ == "__main__":
    main()
