#!/usr/bin/python3
"""Writes bench/RESULTS.md from the JSON files of tools/bench.sh: ours against the peers, as ratios
measured in one run, and where each target of the issues stands (missed ones say by how much)."""
import json
import platform
import sys
from pathlib import Path


def load(folder):
    runs, context = {}, {}
    for path in sorted(Path(folder).glob("bench_*.json")):
        data = json.loads(path.read_text())
        context = data["context"]
        for b in data["benchmarks"]:
            name = b["name"].replace("/iterations:1", "")
            runs[name] = b
    return runs, context


def ns(b):
    """CPU time per iteration in ns: on a shared machine it is steadier than wall time."""
    scale = {"ns": 1, "us": 1e3, "ms": 1e6, "s": 1e9}[b["time_unit"]]
    return b["cpu_time"] * scale


def cpu_model():
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or "unknown CPU"


def verdict(value, target, higher_is_better):
    if value is None:
        return "not measured"
    ok = value >= target if higher_is_better else value <= target
    if ok:
        return "met"
    miss = (target / value if higher_is_better else value / target)
    return f"MISSED by {miss:.2f}x"


def main():
    folder, out = sys.argv[1], sys.argv[2]
    runs, context = load(folder)
    lines = ["# Benchmark results", "",
             f"Machine: {cpu_model()}, {context.get('num_cpus', '?')} CPUs, load average "
             f"{', '.join(f'{x:.2f}' for x in context.get('load_avg', []))} at the start; {context.get('date', '')}.",
             "Written by `tools/bench.sh` (Google Benchmark JSON in build/bench/). Ratios compare runs of one "
             "binary in one session; absolute times move with the load of this shared machine.", ""]

    lines += ["## Kinematics: forward kinematics + 6 x N Jacobian of one frame", "",
              "| robot | ours (ns) | KDL (ns) | ratio | target | verdict |", "|---|---|---|---|---|---|"]
    for robot, peer in (("puma560", "kdlChain/puma560"), ("puma560_salisbury", "kdl/puma560_salisbury")):
        o, p = runs.get(f"ours/{robot}"), runs.get(peer)
        if o and p:
            ratio = ns(p) / ns(o)
            lines.append(f"| {robot} ({int(o.get('nq', 0))} joints) | {ns(o):.0f} | {ns(p):.0f} ({peer.split('/')[0]}) | "
                         f"{ratio:.2f}x faster | >= 3x | {verdict(ratio, 3.0, True)} |")
    lines.append("")

    lines += ["## IK: Puma 560, 6-D pose of the flange, 2000 random in-limit targets", "",
              "Solved = converged with |dp| <= 1e-5 m, angle <= 1e-5 rad and every joint within its limits. Ours: "
              "random restarts within 20 ms per solve (dls) or 2 ms (the others); KDL: one attempt from the start "
              "(it has no restarts). Times are wall-clock per solve.", "",
              "| solver | start | solved (%) | median (us) | p95 (us) | max (us) |", "|---|---|---|---|---|---|"]
    for start in ("zero", "nominal", "random"):
        for name in sorted(k for k in runs if k.startswith("puma6d/") and k.endswith("/" + start)):
            b = runs[name]
            lines.append(f"| {name.split('/')[1]} | {start} | {b['solve_rate_pct']:.2f} | {b['median_us']:.1f} | "
                         f"{b['p95_us']:.1f} | {b['max_us']:.0f} |")
    lines.append("")
    dls = runs.get("puma6d/dls/nominal")
    lma = runs.get("puma6d/kdl-lma/nominal")
    if dls:
        lines += ["| target (issue 3) | measured | verdict |", "|---|---|---|",
                  f"| Puma 6-D from the nominal start, median <= 15 us | {dls['median_us']:.1f} us (dls) | "
                  f"{verdict(dls['median_us'], 15, False)} |",
                  f"| p95 <= 60 us | {dls['p95_us']:.1f} us | {verdict(dls['p95_us'], 60, False)} |",
                  f"| 100 % within the limits | {dls['solve_rate_pct']:.2f} % | {verdict(dls['solve_rate_pct'], 100, True)} |"]
        if lma:
            lines.append(f"| (peer) KDL LMA median | {lma['median_us']:.1f} us, {lma['solve_rate_pct']:.1f} % within limits | "
                         f"ours {lma['median_us'] / dls['median_us']:.1f}x faster |")
        lines.append("")

    lines += ["## IK: the finger paper's 4-DOF position problem from the singular q = 0", "",
              "| solver | time (us) | iterations | converged |", "|---|---|---|---|"]
    for name in sorted(k for k in runs if k.startswith("finger4dof/")):
        b = runs[name]
        lines.append(f"| {name.split('/')[1]} | {ns(b) / 1e3:.1f} | {b['iterations']:.0f} | {'yes' if b['converged'] else 'no'} |")
    lines += ["", "## IK: time to give up on an unreachable target (2.5 m away)", "", "| solver | time (us) |", "|---|---|"]
    for name in sorted(k for k in runs if k.startswith("unreachable/")):
        lines.append(f"| {name.split('/')[1]} | {ns(runs[name]) / 1e3:.2f} |")

    extra = sorted(k for k in runs if not k.startswith(("puma6d/", "finger4dof/", "unreachable/", "ours/", "kdl")))
    if extra:
        lines += ["", "## Other benchmarks", "", "| benchmark | time | counters |", "|---|---|---|"]
        for name in extra:
            b = runs[name]
            counters = ", ".join(f"{k}={v:.4g}" for k, v in b.items()
                                 if isinstance(v, float) and k not in ("real_time", "cpu_time", "iterations"))
            lines.append(f"| {name} | {b['real_time']:.4g} {b['time_unit']} | {counters} |")
    Path(out).write_text("\n".join(lines) + "\n")


if __name__ == "__main__":
    main()
