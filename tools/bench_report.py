#!/usr/bin/python3
"""Writes bench/RESULTS.md from the JSON files of tools/bench.sh: ours against the peers, as ratios
measured in one run, and where each target of the issues stands (missed ones say by how much)."""
import csv
import json
import os
import platform
import re
import statistics
import sys
from datetime import datetime, timedelta
from pathlib import Path


def load(folder):
    """The benchmarks by name, the first binary's context and each binary's start (its date)."""
    runs, contexts = {}, {}
    for path in sorted(Path(folder).glob("bench_*.json")):
        data = json.loads(path.read_text())
        contexts[path.stem] = data["context"]
        for b in data["benchmarks"]:
            name = re.sub(r"/(iterations|min_time):[0-9.]+$", "", b["name"])
            runs[name] = b
    first = min(contexts.values(), key=lambda c: c.get("date", ""), default={})
    return runs, first, {name: c.get("date", "") for name, c in contexts.items()}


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


def kinematics_section(runs, summary):
    """bench_kinematics' peers/<robot>: the median ns per call of each library over interleaved rounds."""
    lines = ["## Kinematics: forward kinematics + 6 x N Jacobian of one frame", "",
             "One binary, one loop: each round runs every library once over the same 1,024 random in-limit "
             "configurations, the order rotating; a library's time is the median over the rounds of its wall time "
             "per call. Pinocchio: `computeFrameJacobian` (LOCAL_WORLD_ALIGNED, the tip's pose in `data.oMf`), "
             "header-only from the `pin` wheel. KDL: the chain solvers for the Puma (its fast path), the tree "
             "solvers for the 15-joint tree.", "",
             "| robot | rounds | ours (ns) | Pinocchio (ns) | ours / Pinocchio | KDL (ns) | KDL / ours | target | verdict |",
             "|---|---|---|---|---|---|---|---|---|"]
    for robot, kdl_key, kdl_name in (("puma560", "kdl_chain_ns", "chain"), ("puma560_salisbury", "kdl_tree_ns", "tree")):
        b = runs.get(f"peers/{robot}")
        if not b:
            continue
        ours = b["ours_ns"]
        kdl_ratio = b[kdl_key] / ours
        verdicts = [verdict(kdl_ratio, 4.0, True)]
        pin = b.get("pinocchio_ns")
        if pin is None:
            pin_cells = ["skipped (" + b.get("label", "no Pinocchio") + ")", "-"]
            verdicts.append("Pinocchio not measured")
        else:
            pin_cells = [f"{pin:.0f}", f"{ours / pin:.2f}"]
            verdicts.insert(0, verdict(ours / pin, 0.7, False))
        judged = "; ".join(v for v in verdicts if v != "met") or "met"
        lines.append(f"| {robot} ({b['nq']:.0f} joints) | {b['rounds']:.0f} | {ours:.0f} | {' | '.join(pin_cells)} | "
                     f"{b[kdl_key]:.0f} ({kdl_name}) | {kdl_ratio:.2f}x | <= 0.7 x Pinocchio, >= 4 x faster than KDL | "
                     f"{judged} |")
        summary.append((f"FK + Jacobian, {robot}", f"{ours:.0f} ns",
                        (f"{pin:.0f} ns (Pinocchio); " if pin is not None else "Pinocchio skipped; ")
                        + f"{b[kdl_key]:.0f} ns (KDL {kdl_name} solvers)",
                        (f"{ours / pin:.2f} x Pinocchio; " if pin is not None else "") + f"{kdl_ratio:.2f}x faster than KDL",
                        "<= 0.7 x Pinocchio, >= 4x faster than KDL", judged))
    return lines + [""]


def control_section(runs, summary):
    lines = ["## Control step: the 15-DOF Puma + Salisbury hand holding an object (whole-hand task, 9 x 15)", "",
             "`hand_arm`: one full step of the memo's scheme (forward kinematics, task error and Jacobian, q_A by "
             "eq. 11, the three projector terms, the gain schedule). `step/<solver>`: one increment of each solver "
             "on the same task and configuration. No peer library runs this scheme. Heap allocations are counted "
             "over the whole timed loop.", "",
             "| what | ours (ns) | allocations per step | target | verdict |", "|---|---|---|---|---|"]
    for name in sorted(k for k in runs if k.startswith("control/")):
        b = runs[name]
        allocs = b["allocs_per_step"]
        target = "<= 3 us, 0 allocations" if name == "control/hand_arm" else "0 allocations"
        verdicts = [verdict(ns(b) / 1e3, 3.0, False)] if name == "control/hand_arm" else []
        verdicts.append("met" if allocs == 0 else f"MISSED: {allocs:.3g} allocations")
        judged = "; ".join(v for v in verdicts if v != "met") or "met"
        lines.append(f"| {name.split('/', 1)[1]} | {ns(b):.0f} | {allocs:.3g} | {target} | {judged} |")
        if name == "control/hand_arm":
            summary.append(("15-DOF hand-arm control step", f"{ns(b) / 1e3:.2f} us, {allocs:.3g} allocations", "-", "-",
                            target, judged))
    steps = [runs[k] for k in runs if k.startswith("control/step/")]
    if steps:
        most = max(b["allocs_per_step"] for b in steps)
        summary.append((f"one step of each of our {len(steps)} solvers (same task)",
                        f"{min(ns(b) for b in steps) / 1e3:.1f} to {max(ns(b) for b in steps) / 1e3:.1f} us, "
                        f"at most {most:.3g} allocations", "-", "-", "0 allocations",
                        "met" if most == 0 else f"MISSED: {most:.3g} allocations"))
    return lines + [""]


def plant_section(runs, summary):
    lines = ["## Plant: ODE steps per second (dt = 1 ms, one substep)", "",
             "Each robot holds its start pose with the fingertip pressed 1 mm into a 3 cm box (one contact point, "
             "checked to be the fingertip's); planar4_free: the planar robot without the box, as in planar_line. A step: servos (PD + gravity compensation), ODE's step, sensors, "
             "contacts. ODE is the engine itself: no peer.", "",
             "| robot | ours (us per step) | steps/s | contacts per step | target | verdict |",
             "|---|---|---|---|---|---|"]
    for name in sorted(k for k in runs if k.startswith("plant/")):
        b = runs[name]
        rate = 1e9 / ns(b)
        robot = name.split("/", 1)[1]
        judged_puma = robot == "puma560_salisbury"
        target, judged = (">= 20,000", verdict(rate, 20000, True)) if judged_puma else ("-", "no target")
        lines.append(f"| {robot} ({b['nq']:.0f} joints) | {ns(b) / 1e3:.1f} | {rate:,.0f} | "
                     f"{b['contacts_per_step']:.2f} | {target} | {judged} |")
        if target != "-":
            summary.append((f"plant steps/s, {robot}, one contact", f"{rate:,.0f}", "-", "-", target, judged))
    return lines + [""]


def runtime_section(folder, runs, summary):
    """Lockstep runs of tools/bench_runtime.sh: median wall time per case; ticks/s with startup (the long
    run) and without it (the difference of the long and short runs); for planar_line --inproc, the floor of a
    tick on this machine (its table writes and its plant step, from bench_logging and bench_plant)."""
    path = Path(folder) / "runtime.tsv"
    lines = ["## Runtime: lockstep ticks per second of `handarm-run` (1 kHz tick)", ""]
    if not path.exists():
        summary.append(("lockstep ticks/s", "not measured", "-", "-", ">= 5,000", "not measured"))
        return lines + ["not measured: no build/bench/runtime.tsv (tools/bench_runtime.sh)", ""]
    cases, loads = {}, []
    for row in csv.DictReader(path.open(), delimiter="\t"):
        loads.append(float(row["load1"]))
        case = cases.setdefault((row["scenario"], row["mode"]), {})
        case.setdefault(float(row["duration_s"]), []).append(row)
    lines += ["Wall time of the whole `handarm-run` command (startup, four processes inside `tools/in-netns.sh` "
              "or `--inproc`, CSV logging, shutdown), median of the repetitions. With startup: ticks of the long run "
              "/ its wall time. Without: (ticks long - ticks short) / (wall long - wall short). Startup: the short "
              "run's wall time less its ticks at the rate without startup (noise can make it negative). 1-minute load "
              f"average before the runs: median {statistics.median(loads):.2f}, max {max(loads):.2f} (on "
              f"{os.cpu_count()} CPUs).", "",
              "| scenario | mode | runs | long run: ticks in wall s | ticks/s with startup | ticks/s without | "
              "startup (s) | target | verdict |", "|---|---|---|---|---|---|---|---|---|"]
    # (with startup, without startup): issue 16's targets; planar_line's four processes keep the first round's.
    targets = {("default", "processes"): (8000, 10000), ("planar_line", "processes"): (5000, None),
               ("planar_line", "inproc"): (50000, None)}
    steady_rates = {}
    for (scenario, mode), by_duration in cases.items():
        short, long_ = (by_duration[d] for d in sorted(by_duration))
        wall = {d: statistics.median(int(r["wall_us"]) for r in by_duration[d]) / 1e6 for d in by_duration}
        ticks = {d: int(by_duration[d][0]["ticks"]) for d in by_duration}
        d_short, d_long = sorted(by_duration)
        with_startup = ticks[d_long] / wall[d_long]
        steady = (ticks[d_long] - ticks[d_short]) / (wall[d_long] - wall[d_short])
        startup = wall[d_short] - ticks[d_short] / steady
        steady_rates[(scenario, mode)] = (with_startup, steady)
        target_with, target_without = targets.get((scenario, mode), (None, None))
        target = "; ".join(t for t in (target_with and f">= {target_with:,}",
                                       target_without and f">= {target_without:,} without startup") if t) or "-"
        judged = "; ".join(v for v in (target_with and verdict(with_startup, target_with, True),
                                       target_without and verdict(steady, target_without, True) + " without startup")
                           if v) or "no target"
        lines.append(f"| {scenario} | {mode} | {len(short)} + {len(long_)} | {ticks[d_long]} in {wall[d_long]:.3f} | "
                     f"{with_startup:,.0f} | {steady:,.0f} | {startup:.3f} | {target} | {judged} |")
        if target_with:
            summary.append((f"lockstep ticks/s, {scenario}, {mode}",
                            f"{with_startup:,.0f} ({steady:,.0f} without startup)", "-", "-", target, judged))
    signed, unsigned = steady_rates.get(("default", "processes")), steady_rates.get(("default", "processes_unsigned"))
    if signed and unsigned:
        # Issue 27: the MACs may cost the four-process lockstep run at most 5 % of its ticks/s, in the same run.
        ratio = signed[1] / unsigned[1]
        lines += ["", f"Every message signed and checked (the default) against `run.authenticate: false`, default, four "
                  f"processes: {signed[1]:,.0f} against {unsigned[1]:,.0f} ticks/s without startup ({ratio:.3f}; with "
                  f"startup {signed[0] / unsigned[0]:.3f})."]
        summary.append(("lockstep ticks/s signed / unsigned (default, processes, without startup)", f"{ratio:.3f}", "-",
                        "-", ">= 0.95", verdict(ratio, 0.95, True)))
    for name in ("mac/sign/state/9", "mac/sign/state/43"):
        if name in runs:
            both = runs.get(name.replace("/sign/", "/sign_and_verify/"))
            joints = name.rsplit("/", 1)[1]
            sign_us, check_us = ns(runs[name]) / 1e3, (ns(both) - ns(runs[name])) / 1e3 if both else float("nan")
            summary.append((f"the MAC of a {joints}-joint state ({runs[name]['bytes']:.0f} bytes): sign; check",
                            f"{sign_us:.2f} us; {check_us:.2f} us", "-", "-", "<= 1 us each",
                            "; ".join(verdict(v, 1.0, False) for v in (sign_us, check_us))))
    writes, plant = runs.get("tick_table_writes/planar_line"), runs.get("plant/planar4_free")
    if writes and plant:
        floor_us = (ns(writes) + ns(plant)) / 1e3
        floor = (f"A planar_line tick in one process cannot take less than its {writes['tables']:.0f} table rows, "
                 f"each a write(2) so that it survives a crash of the logger in its tick ({ns(writes) / 1e3:.1f} us, "
                 f"bench_logging), and its plant step ({ns(plant) / 1e3:.1f} us in free space, bench_plant): "
                 f"{floor_us:.1f} us, at most {1e6 / floor_us:,.0f} ticks/s on this machine before any control, "
                 "messaging or number formatting.")
        lines += ["", floor]
        summary.append(("floor of a planar_line --inproc tick (its table writes + its plant step)",
                        f"{floor_us:.1f} us = {1e6 / floor_us:,.0f} ticks/s", "-", "-", "-", "no target"))
    unseen = [r for by_duration in cases.values() for rows in by_duration.values() for r in rows
              if r["ticks_seen"] != r["ticks"]]
    if unseen:
        lines += ["", f"{len(unseen)} completed run(s) where the launcher's summary saw fewer ticks than were run: "
                  + ", ".join(f"{r['scenario']} {r['mode']} {r['duration_s']} s: {r['ticks_seen']} of {r['ticks']}"
                              for r in unseen) + "."]
    return lines + [""] + realtime_section(folder, summary)


def realtime_section(folder, summary):
    """The real-time runs of tools/bench_runtime.sh: run.priority 0, 50, and 50 with run.cpus beside a CPU hog.
    The launcher's state -> command latency and the plant's steps without an on-time command (late: the command
    came after the step; missing: none came)."""
    lines = ["## Runtime: the real-time 1 kHz loop (four processes, wall clock)", ""]
    path = Path(folder) / "realtime.tsv"
    rows = list(csv.DictReader(path.open(), delimiter="\t")) if path.exists() else []
    if not rows:
        summary.append(("real-time 1 kHz loop", "not measured", "-", "-", "p99 <= 500 us, 0 missed", "not measured"))
        return lines + ["not measured: no build/bench/realtime.tsv (tools/bench_runtime.sh)", ""]
    table = ["| run.priority | run.cpus | CPU hog | latency p50 (us) | p99 (us) | max (us) | steps | late | missing | "
             "load1 | target | verdict |", "|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        late, missing = int(r["late"]), int(r["missing"])
        steps = int(r["on_time"]) + late + missing
        missed = late + missing
        share = 100 * missed / steps
        if r["hog"] == "yes":  # issue 16: pinned, at a priority, beside a hog
            target = "p99 <= 300 us, <= 0.05 % missed"
            missed_verdict = "met" if share <= 0.05 else f"MISSED: {missed} ticks ({share:.2f} %)"
            p99_verdict = verdict(float(r["p99_us"]), 300, False)
        else:
            target = "p99 <= 500 us, 0 missed"
            missed_verdict = "met" if missed == 0 else f"MISSED: {missed} ticks ({share:.2f} %)"
            p99_verdict = verdict(float(r["p99_us"]), 500, False)
        judged = "; ".join(v for v in (p99_verdict, missed_verdict) if v != "met") or "met"
        ours = (f"latency p50 {r['p50_us']} us, p99 {r['p99_us']} us, max {r['max_us']} us; {missed} of {steps:,} steps "
                f"without an on-time command ({late} late, {missing} missing)")
        setting = f"run.priority {r['priority']}" + (", run.cpus, a CPU hog beside it" if r["hog"] == "yes" else "")
        summary.append((f"real-time 1 kHz loop over {r['duration_s']} s (planar, four processes, {setting})", ours, "-",
                        "-", target, judged))
        table.append(f"| {r['priority']} | {r['cpus']} | {r['hog']} | {r['p50_us']} | {r['p99_us']} | {r['max_us']} | "
                     f"{steps:,} | {late} | {missing} | {r['load1']} | {target} | {judged} |")
    floor = []
    wakeup = Path(folder) / "wakeup.tsv"  # bench/wakeup_latency.cpp
    if wakeup.exists():
        w = next(csv.DictReader(wakeup.open(), delimiter="\t"))
        wakeups = int(w["wakeups"])
        floor = [f"What the machine allows (`bench/wakeup_latency.cpp`, just before the runs): a lone thread under "
                 f"SCHED_FIFO {w['priority']} sleeping to each 1 ms deadline for {w['seconds']} s, with nothing else "
                 f"to do, woke more than 500 us late {w['late_500us']} times and more than 1 ms late "
                 f"{w['late_1ms']} times of {wakeups:,} ({100 * int(w['late_1ms']) / wakeups:.2f} %; p99 "
                 f"{w['p99_us']} us, max {w['max_us']} us). A run's plant cannot step on time more often than this "
                 "thread wakes on time.", ""]
        summary.append((f"the machine's floor: a lone SCHED_FIFO thread at 1 kHz for {w['seconds']} s (no run)",
                        f"{w['late_1ms']} of {wakeups:,} wake-ups more than 1 ms late "
                        f"({100 * int(w['late_1ms']) / wakeups:.2f} %), max {w['max_us']} us", "-", "-",
                        "(a real-time run cannot miss fewer)", "-"))
    r = rows[0]
    return lines + floor + [f"`{r['scenario']}` at 1 kHz with run.clock: realtime for {r['duration_s']} s, four processes "
                    "inside `tools/in-netns.sh`, at run.priority 0 (the normal scheduler) and 50 (SCHED_FIFO for the "
                    "plant and the IK; absent where the system refuses it), and at 50 with the plant and the IK on "
                    "CPU 1 and the supervisor and the logger on CPU 0 (run.cpus) while a busy loop runs beside the run "
                    "(the CPU hog). Latency: the launcher's view of state -> command, which under a priority is a "
                    "process of normal priority's view and understates the loop's. Missed: the plant's steps with a "
                    "late command or none (`plant.log`). load1: the 1-minute load average before the run (the target "
                    "is for an otherwise idle machine).", ""] + table + [""]


MATRIX_GAIN_FEWER = 10.0  # issue 29: memo section 7's matrix gain against eq. 11's scalar gain, median iterations


def matrix_gain_section(runs, summary):
    """bench_ik's matrix_gain/*: memo section 7's matrix gain beside eq. 11's scalar gain, one descent each."""
    lines = ["## IK: memo §7's matrix gain against eq. 11's scalar gain (Puma 6-D pose, 2000 targets)", ""]
    found = [(start, runs[f"matrix_gain/{start}"]) for start in ("near", "zero") if f"matrix_gain/{start}" in runs]
    if not found:
        return lines + ["not measured: no matrix_gain/* in bench_ik's JSON", ""]
    lines += ["The targets of the IK section (metres and radians), one descent from the start (no restart, no time "
              "budget, at most 20,000 iterations) to the default tolerance 1e-6: `jt` (eq. 11's λ_n) and `jt-matrix` "
              "with k directions (Λ_n: eq. 11's optimal step over k conjugate directions; docs/beyond.md). Start "
              "`near`: within 0.2 rad of an answer (a tracking loop's case); `zero`: q = 0. Converged: of all 2000 "
              "targets; iterations and times (wall clock per solve): medians over the targets every gain converged "
              "on (the same targets for each).", "",
              "| start | gain | converged (%) | median iterations | x fewer than eq. 11 | median (us) |",
              "|---|---|---|---|---|---|"]
    for start, b in found:
        scalar = b["scalar_median_iterations"]
        for gain, label in (("scalar", "eq. 11 (jt)"), ("matrix2", "k = 2"), ("matrix3", "k = 3 (default)"),
                            ("matrix6", "k = 6")):
            fewer = scalar / b[f"{gain}_median_iterations"] if b[f"{gain}_median_iterations"] else float("nan")
            lines.append(f"| {start} ({b['common_targets']:.0f} common) | {label} | {b[f'{gain}_converged_pct']:.2f} | "
                         f"{b[f'{gain}_median_iterations']:.0f} | {fewer:.1f} | {b[f'{gain}_median_us']:.1f} |")
    lines.append("")
    near = dict(found).get("near")
    if near:
        fewer = near["scalar_median_iterations"] / near["matrix3_median_iterations"]
        summary.append(("Memo §7's matrix gain (k = 3) against eq. 11's λ_n: median iterations to 1e-6, Puma pose "
                        "from near an answer",
                        f"{near['matrix3_median_iterations']:.0f} iterations, {near['matrix3_median_us']:.0f} us",
                        f"eq. 11: {near['scalar_median_iterations']:.0f} iterations, "
                        f"{near['scalar_median_us']:.0f} us", f"{fewer:.1f}x fewer",
                        f">= {MATRIX_GAIN_FEWER:g}x fewer iterations",
                        verdict(fewer, MATRIX_GAIN_FEWER, True)))
    return lines


def script_results(folder, script, heading, what_and_target, summary):
    """A section's first lines and the JSON of bench/SCRIPT.py in the folder; without it, the lines saying so, None,
    and the target's row marked not measured."""
    lines = [heading, ""]
    path = Path(folder) / f"{script}.json"
    if not path.exists():
        what, target = what_and_target
        summary.append((what, "not measured", "-", "-", target, "not measured"))
        return lines + [f"not measured: no build/bench/{script}.json (bench/{script}.py)", ""], None
    return lines, json.loads(path.read_text())


def python_section(folder, summary):
    """bench/python_peers.py: handarm from Python beside the peers on the same Puma targets."""
    lines, data = script_results(folder, "python_peers",
                                 "## From Python: handarm beside the Python IK and kinematics libraries "
                                 "(bench/python_peers.py)", ("IK and FK + Jacobian from Python", "-"), summary)
    if data is None:
        return lines
    results = data["results"]
    ours = results["handarm"]
    lines += [f"{data['targets']} random in-limit Puma 560 targets (seed {data['seed']}), one process per library, "
              f"{data['date']}, 1-minute load {data['load_avg'][0]:.2f}. Solved = an independent FK (standard DH, in the "
              "script) of the answer within 1e-5 m and 1e-5 rad of the target and every joint within the URDF's "
              "limits. Times are wall clock per call from Python; FK + Jacobian: the mean per call over 1,000 "
              "configurations, the fastest of the rounds.", "",
              "| library | IK call | solved (%) | median (us) | p95 (us) | FK + Jacobian call | FK + Jacobian (us) |",
              "|---|---|---|---|---|---|---|"]
    for r in results.values():
        lines.append(f"| {r['library']} {r['version']} | {r['ik_call']} | {r['solved_pct']:.2f} ({r['count']}) | "
                     f"{r['median_us']:.1f} | {r['p95_us']:.1f} | {r.get('fk_jacobian_call', '-')} | "
                     + (f"{r['fk_jacobian_us']:.2f} |" if "fk_jacobian_us" in r else "- |"))
    for peer, why in data["skipped"].items():
        lines.append(f"| {peer} | skipped: {why} | | | | | |")
    peers = [r for k, r in results.items() if k != "handarm"]
    fastest = min(peers, key=lambda r: r["median_us"]) if peers else None
    judged = "; ".join(v for v in (verdict(ours["median_us"], 15, False), verdict(ours["p95_us"], 80, False),
                                   verdict(ours["solved_pct"], 100, True)) if v != "met") or "met"
    summary.append(("Puma 6-D IK from Python, one `handarm.ik` call per target (" + data["date"][:10] + ", load "
                    f"{data['load_avg'][0]:.1f})",
                    f"median {ours['median_us']:.1f} us, p95 {ours['p95_us']:.1f} us, {ours['solved_pct']:.2f} %",
                    "; ".join(f"{r['library']} median {r['median_us']:.0f} us, {r['solved_pct']:.1f} %" for r in peers)
                    or "peers skipped",
                    f"{fastest['median_us'] / ours['median_us']:.1f}x faster than {fastest['library']}" if fastest else "-",
                    "median <= 15 us, p95 <= 80 us, 100 %", judged))
    cpp = ours.get("cpp_batch_us")
    if cpp:
        ratio = ours["batch_us"] / cpp
        summary.append(("`handarm.ik_batch` on the same targets (same run; each target's fastest of "
                        "alternating rounds)", f"{ours['batch_us'] / data['targets']:.1f} us per target",
                        f"{cpp / data['targets']:.1f} us per target (C++: `handarm-kin ik --batch`'s solves)",
                        f"{ratio:.2f} x C++", "<= 1.1 x C++", verdict(ratio, 1.1, False)))
    pin = results.get("pinocchio")
    if pin and "fk_jacobian_us" in pin:
        ratio = ours["fk_jacobian_us"] / pin["fk_jacobian_us"]
        rtb = results.get("rtb")
        summary.append(("FK + Jacobian per call from Python, Puma (same run)", f"{ours['fk_jacobian_us']:.2f} us",
                        f"{pin['fk_jacobian_us']:.2f} us (Pinocchio)"
                        + (f", {rtb['fk_jacobian_us']:.1f} us (RTB)" if rtb and "fk_jacobian_us" in rtb else ""),
                        f"{ratio:.2f} x Pinocchio", "<= Pinocchio's", verdict(ratio, 1.0, False)))
    return lines + [""]


STACK_STEP_SPEEDUP, STACK_ERROR_SHARE = 10.0, 1.2  # issue 29: the stack against pink on the same stack
STACK_TASKS = {"fingertip_error_m": ("the fingertips (1)", 1e3, "mm"),
               "palm_orientation_error_rad": ("the palm's orientation (2)", 1e3, "mrad"),
               "palm_position_error_m": ("the palm's position (3)", 1e3, "mm")}


def task_stack_section(folder, summary):
    """bench/task_stack_peers.py: the stack of tasks beside pink on the same grasp."""
    lines, data = script_results(folder, "task_stack_peers", "## A stack of tasks beside pink (bench/task_stack_peers.py)",
                                 ("stack of tasks against pink", "-"), summary)
    if data is None:
        return lines
    errors, steps = data["errors"], data["step_us"]
    lines += [f"`{data['config']}` ({data['ticks']} ticks of 5 ms on the kinematic plant, load {data['load']:.2f}): "
              "the grasp's three fingertips first, the palm's orientation second, its position third (in conflict). "
              f"pink {data['pink_version']}: one QP a step (daqp), weights {data['pink_weights']}, gain 1. Errors by "
              "the same FK (Pinocchio's) per tick; steps: handarm's IK step (ik_status.csv), pink's solve_ik; "
              "limit violations: ticks x joints outside the URDF's limits.", "",
              "| | " + " | ".join(f"{label} max / RMS ({unit})" for label, _, unit in STACK_TASKS.values())
              + " | limit violations | step (us) |", "|---" * (len(STACK_TASKS) + 3) + "|"]
    for name, judged in errors.items():
        cells = [f"{judged[task]['max'] * scale:.3g} / {judged[task]['rms'] * scale:.3g}"
                 for task, (_, scale, _) in STACK_TASKS.items()]
        lines.append(f"| {name} | " + " | ".join(cells) + f" | {judged['limit_violations']} | {steps[name]:.1f} |")
    lines.append("")
    ours = "handarm, pink's gains"
    speedup = steps["pink"] / steps[ours]
    shares = {label: errors[ours][task]["max"] / errors["pink"][task]["max"] for task, (label, _, _) in STACK_TASKS.items()}
    worst = max(shares, key=shares.get)
    summary.append((f"stack of tasks against pink, the same stack ({data['config']})",
                    f"step {steps[ours]:.1f} us; max error / pink's: "
                    + ", ".join(f"{label} {share:.2f}" for label, share in shares.items()),
                    f"pink step {steps['pink']:.0f} us", f"{speedup:.1f}x faster; worst {worst} {shares[worst]:.2f} x",
                    f">= {STACK_STEP_SPEEDUP:g}x faster, every task's error <= {STACK_ERROR_SHARE:g} x pink's",
                    "; ".join(v for v in (verdict(speedup, STACK_STEP_SPEEDUP, True),
                                          verdict(shares[worst], STACK_ERROR_SHARE, False)) if v != "met") or "met"))
    return lines


REAL_ROBOTS_SPEEDUP, REAL_ROBOTS_SOLVED = 10.0, 99.5  # issue 25: the default call against TRAC-IK, every tip


def real_robots_section(folder, summary):
    """bench/real_robots.py: every tip of example-robot-data's arms and hands, handarm beside TRAC-IK and
    Pinocchio; a verdict per tip on issue 25's targets for the default call."""
    lines, data = script_results(folder, "real_robots", "## Real robots (example-robot-data 6.0.0)",
                                 ("real robots: IK with the default settings (`IkSolver.solve`) against TRAC-IK, "
                                  "every tip", f">= {REAL_ROBOTS_SPEEDUP:g}x TRAC-IK's median, >= "
                                  f"{REAL_ROBOTS_SOLVED} % solved"), summary)
    if data is None:
        return lines
    rows, about = data["rows"], data["libraries"]
    robots = sorted({r["robot"] for r in rows})
    load = data["load_avg"]
    lines += [f"`bench/real_robots.py`, {data['date']}; {cpu_model()}, {os.cpu_count()} CPUs, load average "
              f"{', '.join(f'{x:.2f}' for x in load)} at the start, "
              f"{', '.join(f'{x:.2f}' for x in data['end_load_avg'])} at the end. Every tip of the {len(robots)} "
              f"robots of `tests/real_robots/robots.txt` ({len(rows)} tips: each chain of moving joints' deepest "
              f"leaf link, as `ctest -L real_robots` takes them), {data['targets']} reachable targets per tip: Pinocchio's FK of "
              f"the tip at the first {data['targets']} random in-limit configurations of the tests' IK stream, 6-D "
              "poses for the finger tips too (the tests solve 6-D poses at every tip). One process per library and "
              "robot. Solved = Pinocchio's FK (`mimic=True`) of the answer within 1e-5 m and 1e-5 rad of the target "
              "and the joints that move the tip within their limits, counted on the first round's answers (one "
              "call per target, as a user makes it). Times are wall clock per call from Python, median and p95 over "
              "all the targets, solved or not: for handarm and TRAC-IK each target's fastest call of "
              f"{data['rounds']} rounds over all the targets (on this shared machine a call now and then waits a "
              "time slice, about 4 ms, for a CPU; TRAC-IK's, which waits for both of its threads, more often), for "
              "Pinocchio's CLIK loop (10-100 ms a target) one round. FK + Jacobian: the mean per call over the "
              "tip's configurations, the fastest of 15 rounds. x TRAC-IK = TRAC-IK's median / the library's.", ""]
    for library in ("handarm", "tracik", "pinocchio"):
        if library in about:
            a = about[library]
            lines.append(f"- {a['library']} {a['version']}: IK `{a['ik_call']}`"
                         + (f"; FK + Jacobian `{a['fk_jacobian_call']}`" if "fk_jacobian_call" in a else "") + ".")
    lines += ["- TRAC-IK: pytracik 0.0.3 reads the limits of a joint with a `<safety_controller>` as "
              "[max(lower, 0), min(upper, 0)] (the Panda's arm held at 0), so its chain's limits are set to the "
              "URDF's `<limit>` values through its `joint_limits` setter; it knows no mimic joints (KDL's parser): a "
              "mimic joint on its chain is a joint of its own, its value is mapped to its leader's, and where a "
              "leader and its mimic are both on the chain (Alex's Psyonic fingers) the leader's own value is taken "
              "and the check sees whether the pose holds.", "",
              "- handarm's IK is timed twice on the same targets: prepared per tip (`IkSolver`, the verdict's, as "
              "TRAC-IK's solver is made once per tip) and as the one call `handarm.ik(robot, tip, T)`, which parses "
              "its options and finds its cached solver on every call (the `handarm.ik()` column).", "",
              f"Verdict: issue 25's targets for the default settings, >= {REAL_ROBOTS_SPEEDUP:g}x TRAC-IK's median "
              f"and >= {REAL_ROBOTS_SOLVED} % solved, on every tip.", "",
              "| robot | tip (joints) | FK + J handarm (us) | FK + J Pinocchio (us) | handarm IK median / p95 (us) | "
              "solved (%) | x TRAC-IK | handarm.ik() median (us) | TRAC-IK median / p95 (us) | solved (%) | "
              "Pinocchio CLIK median / p95 (us) | solved (%) | x TRAC-IK | verdict |",
              "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"]

    def ik_cells(r, tracik):
        if not r:
            return ["skipped", "-"] + (["-"] if tracik is not None else [])
        cells = [f"{r['median_us']:.0f} / {r['p95_us']:.0f}", f"{r['solved_pct']:.1f}"]
        if tracik is not None:
            ratio = tracik["median_us"] / r["median_us"] if tracik else None
            cells.append("-" if ratio is None else f"{ratio:.1f}" if ratio >= 1 else f"{ratio:.2f}")
        return cells

    speedups, solved = [], []  # (value, robot tip) per measured tip
    for row in rows:
        ours, tracik, pin = row.get("handarm"), row.get("tracik"), row.get("pinocchio")
        name = f"{row['robot']} {row['tip']}"
        joints = str(row["joints"]) + (f", {row['independent']} independent" if row["independent"] != row["joints"]
                                       else "")
        verdicts = []
        if ours and tracik:
            speedup = tracik["median_us"] / ours["median_us"]
            speedups.append((speedup, name))
            verdicts.append(verdict(speedup, REAL_ROBOTS_SPEEDUP, True))
        else:
            verdicts.append("speed not measured")
        if ours:
            solved.append((ours["solved_pct"], name))
            if ours["solved_pct"] < REAL_ROBOTS_SOLVED:
                verdicts.append(f"MISSED: {ours['solved_pct']:.1f} % solved")
        judged = "; ".join(v for v in verdicts if v != "met") or "met"
        fk = [f"{r['fk_jacobian_us']:.2f}" if r and "fk_jacobian_us" in r else "-" for r in (ours, pin)]
        one_call = f"{ours['ik_median_us']:.0f}" if ours and "ik_median_us" in ours else "-"
        lines.append(f"| {row['robot']} | {row['tip']} ({joints}) | {' | '.join(fk)} | "
                     f"{' | '.join(ik_cells(ours, tracik or {}))} | {one_call} | {' | '.join(ik_cells(tracik, None))} | "
                     f"{' | '.join(ik_cells(pin, tracik or {}))} | {judged} |")
    lines.append("")
    lines += [rejected_answers(rows, about), ""]
    if data["skipped"]:
        lines += ["Skipped: " + "; ".join(f"{what}: {why}" for what, why in data["skipped"].items()) + ".", ""]
    real_robots_summary(data, speedups, solved, summary)
    return lines


def rejected_answers(rows, about):
    """The sentence on the answers a library gave as solved that the check rejected, and why."""
    rejected = []
    for library in ("handarm", "tracik", "pinocchio"):
        measured = [r[library] | {"name": f"{r['robot']} {r['tip']}"} for r in rows if r.get(library)]
        off = sorted(((r["rejected_off"], r["name"]) for r in measured if r["rejected_off"]), reverse=True)
        limits = [r for r in measured if r["rejected_limits"]]
        parts = []
        if off:
            parts.append(f"{sum(n for n, _ in off)} off the target on {len(off)} tips ("
                         + ", ".join(f"{name} {n}" for n, name in off[:4]) + (", ..." if len(off) > 4 else "") + ")")
        if limits:
            parts.append(f"{sum(r['rejected_limits'] for r in limits)} on the target but out of the limits on "
                         f"{len(limits)} tips, by up to {max(r['max_overshoot'] for r in limits):.3g}")
        if parts:
            rejected.append(f"{about[library]['library']}: " + "; ".join(parts))
    return ("Answers a library returned as solved that the check rejected (more than 1e-5 off the target, or out of "
            "the limits): " + (". ".join(rejected) if rejected else "none") + ".")


def real_robots_summary(data, speedups, solved, summary):
    """The rows of the targets table: issue 25's two targets for the default call, and FK + Jacobian (no target)."""
    rows, about = data["rows"], data["libraries"]
    tips = f"{len(rows)} tips of {len({r['robot'] for r in rows})} robots, {data['targets']} targets each"
    if speedups:
        slow = sorted(s for s in speedups if s[0] < REAL_ROBOTS_SPEEDUP)
        worst = min(speedups)
        medians = [r["handarm"]["median_us"] for r in rows if r.get("handarm")]
        theirs = [r["tracik"]["median_us"] for r in rows if r.get("tracik")]
        summary.append((f"real robots: IK with the default settings (`IkSolver.solve`) against TRAC-IK, median per tip ({tips}; "
                        f"{data['date'][:10]}, load {data['load_avg'][0]:.1f})",
                        f"median {min(medians):.0f} to {max(medians):.0f} us; >= {REAL_ROBOTS_SPEEDUP:g}x on "
                        f"{len(speedups) - len(slow)} of {len(speedups)} tips",
                        f"TRAC-IK median {min(theirs):.0f} to {max(theirs):.0f} us",
                        f"{worst[0]:.1f}x (worst: {worst[1]}) to {max(speedups)[0]:.0f}x, median over tips "
                        f"{statistics.median(s for s, _ in speedups):.1f}x",
                        f">= {REAL_ROBOTS_SPEEDUP:g}x TRAC-IK's median on every tip",
                        "met" if not slow else f"MISSED on {len(slow)} of {len(speedups)} tips, by up to "
                                               f"{REAL_ROBOTS_SPEEDUP / worst[0]:.2f}x ({worst[1]})"))
    if solved:
        short = sorted(s for s in solved if s[0] < REAL_ROBOTS_SOLVED)
        worst = min(solved)

        def peer_solved(library):
            shares = [r[library]["solved_pct"] for r in rows if r.get(library)]
            return (f"{about[library]['library']}: >= {REAL_ROBOTS_SOLVED} % on "
                    f"{sum(s >= REAL_ROBOTS_SOLVED for s in shares)} of {len(shares)} tips" if shares else None)

        summary.append((f"real robots: IK with the default settings, share solved per tip ({tips})",
                        f">= {REAL_ROBOTS_SOLVED} % on {len(solved) - len(short)} of {len(solved)} tips; worst "
                        f"{worst[0]:.1f} % ({worst[1]})",
                        "; ".join(filter(None, (peer_solved(p) for p in ("tracik", "pinocchio") if p in about)))
                        or "-", "-", f">= {REAL_ROBOTS_SOLVED} % solved on every tip",
                        "met" if not short else f"MISSED on {len(short)} of {len(solved)} tips: "
                                                + ", ".join(f"{n} {s:.1f} %" for s, n in short)))
    ratios = [r["handarm"]["fk_jacobian_us"] / r["pinocchio"]["fk_jacobian_us"] for r in rows
              if r.get("handarm") and r.get("pinocchio")]
    if ratios:
        ours = [r["handarm"]["fk_jacobian_us"] for r in rows if r.get("handarm")]
        theirs = [r["pinocchio"]["fk_jacobian_us"] for r in rows if r.get("pinocchio")]
        summary.append((f"real robots: FK + Jacobian per call from Python, per tip ({len(ratios)} tips)",
                        f"{min(ours):.2f} to {max(ours):.2f} us",
                        f"{min(theirs):.2f} to {max(theirs):.2f} us (Pinocchio)",
                        f"{min(ratios):.2f} to {max(ratios):.2f} x Pinocchio", "-", "no target"))


def main():
    folder, out = sys.argv[1], sys.argv[2]
    runs, context, dates = load(folder)
    # A binary run again on its own (hours after the others) is named with its date.
    start = context.get("date", "")
    later = [f"{name} {date}" for name, date in sorted(dates.items())
             if date and start and datetime.fromisoformat(date) - datetime.fromisoformat(start) > timedelta(hours=1)]
    summary = []  # (what, ours, peer, ratio, target, verdict): every target of the issues, in one table
    lines = ["# Benchmark results", "",
             f"Machine: {cpu_model()}, {context.get('num_cpus', '?')} CPUs, load average "
             f"{', '.join(f'{x:.2f}' for x in context.get('load_avg', []))} at the start; {context.get('date', '')}"
             + (f"; run again later: {', '.join(later)}." if later else "."),
             "Written by `tools/bench.sh` (Google Benchmark JSON and tools/bench_runtime.sh's runtime.tsv and "
             "realtime.tsv in build/bench/). Ratios compare runs of one binary in one session; absolute times move with the load "
             "of this shared machine. Times are CPU time per iteration unless a section says otherwise.", ""]

    lines += kinematics_section(runs, summary)

    lines += ["## IK: Puma 560, 6-D pose of the flange, 2000 random in-limit targets", "",
              "Solved = converged with |dp| <= 1e-5 m, angle <= 1e-5 rad and every joint within its limits. Ours: "
              "the default call, `solve(task, target, q)` with no options (tolerance 1e-6, restarts while the 20 ms "
              "budget lasts, each solver's own iteration cap and stall detection); KDL: one attempt from the start "
              "(it has no restarts). Times are wall-clock per solve.", "",
              "| solver | start | solved (%) | median (us) | p95 (us) | max (us) |", "|---|---|---|---|---|---|"]
    for start in ("zero", "nominal", "random"):
        for name in sorted(k for k in runs if k.startswith("puma6d/") and k.endswith("/" + start)):
            b = runs[name]
            lines.append(f"| {name.split('/')[1]} | {start} | {b['solve_rate_pct']:.2f} | {b['median_us']:.1f} | "
                         f"{b['p95_us']:.1f} | {b['max_us']:.0f} |")
    lines.append("")
    dls = runs.get("puma6d/dls/zero")
    lma = runs.get("puma6d/kdl-lma/zero")
    finger = runs.get("finger_default/dls")
    far = runs.get("unreachable/dls")
    if dls:
        lines += ["| target (issue 16, the default call) | measured | verdict |", "|---|---|---|",
                  f"| Puma 6-D from q = 0, median <= 8 us | {dls['median_us']:.1f} us (dls) | "
                  f"{verdict(dls['median_us'], 8, False)} |",
                  f"| p95 <= 50 us | {dls['p95_us']:.1f} us | {verdict(dls['p95_us'], 50, False)} |",
                  f"| 100 % within the limits | {dls['solve_rate_pct']:.2f} % | {verdict(dls['solve_rate_pct'], 100, True)} |"]
        if finger:
            lines += [f"| Shadow finger position from q = 0, median <= 4 us | {finger['median_us']:.1f} us, "
                      f"{finger['solve_rate_pct']:.2f} % | {verdict(finger['median_us'], 4, False)} |"]
        if far:
            lines += [f"| unreachable answered in <= 30 us | {ns(far) / 1e3:.2f} us | {verdict(ns(far) / 1e3, 30, False)} |"]
        if lma:
            lines.append(f"| (peer) KDL LMA median | {lma['median_us']:.1f} us, {lma['solve_rate_pct']:.1f} % within limits | "
                         f"ours {lma['median_us'] / dls['median_us']:.1f}x faster |")
        lines.append("")
        judged = "; ".join(v for v in (verdict(dls["median_us"], 8, False), verdict(dls["p95_us"], 50, False),
                                       verdict(dls["solve_rate_pct"], 100, True)) if v != "met") or "met"
        summary.append(("Puma 6-D IK from q = 0, the default call (dls)",
                        f"median {dls['median_us']:.1f} us, p95 {dls['p95_us']:.1f} us, "
                        f"{dls['solve_rate_pct']:.2f} % within limits",
                        f"median {lma['median_us']:.1f} us, {lma['solve_rate_pct']:.1f} % (KDL LMA)" if lma else "-",
                        f"{lma['median_us'] / dls['median_us']:.1f}x faster" if lma else "-",
                        "median <= 8 us, p95 <= 50 us, 100 % within limits", judged))
    if finger:
        summary.append(("Shadow finger position IK from q = 0, the default call (dls)",
                        f"median {finger['median_us']:.1f} us, {finger['solve_rate_pct']:.2f} % within limits", "-", "-",
                        "median <= 4 us, 100 %", "; ".join(v for v in (verdict(finger["median_us"], 4, False),
                                                                        verdict(finger["solve_rate_pct"], 100, True))
                                                             if v != "met") or "met"))
    if far:
        summary.append(("unreachable target answered (dls, default call)", f"{ns(far) / 1e3:.2f} us", "-", "-",
                        "<= 30 us", verdict(ns(far) / 1e3, 30, False)))

    lines += ["## IK: the Shadow finger's fingertip position, 2000 random in-limit targets from q = 0", "",
              "The default call, position task, within the joint limits; wall-clock per solve.", "",
              "| solver | solved (%) | median (us) | p95 (us) | max (us) |", "|---|---|---|---|---|"]
    for name in sorted(k for k in runs if k.startswith("finger_default/")):
        b = runs[name]
        lines.append(f"| {name.split('/')[1]} | {b['solve_rate_pct']:.2f} | {b['median_us']:.1f} | {b['p95_us']:.1f} | "
                     f"{b['max_us']:.0f} |")
    lines.append("")

    lines += ["## IK: the finger paper's 4-DOF position problem from the singular q = 0 (the paper's settings, one descent)", "",
              "| solver | time (us) | iterations | converged |", "|---|---|---|---|"]
    for name in sorted(k for k in runs if k.startswith("finger4dof/")):
        b = runs[name]
        lines.append(f"| {name.split('/')[1]} | {ns(b) / 1e3:.1f} | {b['iterations']:.0f} | {'yes' if b['converged'] else 'no'} |")
    lines += ["", "## IK: time to give up on an unreachable target (2.5 m away)", "", "| solver | time (us) |", "|---|---|"]
    for name in sorted(k for k in runs if k.startswith("unreachable/")):
        lines.append(f"| {name.split('/')[1]} | {ns(runs[name]) / 1e3:.2f} |")

    lines += [""] + matrix_gain_section(runs, summary)
    lines += python_section(folder, summary) + real_robots_section(folder, summary) + task_stack_section(folder,
                                                                                                          summary)
    lines += control_section(runs, summary) + plant_section(runs, summary) + runtime_section(folder, runs, summary)
    scaling = Path(folder) / "scaling.md"  # tools/scaling.py
    if scaling.exists():
        lines += scaling.read_text().splitlines()
    header = 5  # title, blank, machine, how it was measured, blank
    lines[header:header] = (["## Targets", "", "| what | ours | peer | ratio | target | verdict |",
                             "|---|---|---|---|---|---|"] + [f"| {' | '.join(row)} |" for row in summary] + [""])

    extra = sorted(k for k in runs if not k.startswith(("puma6d/", "matrix_gain/", "finger4dof/", "finger_default/",
                                                        "unreachable/",
                                                        "peers/", "control/", "plant/", "scaling/",
                                                        "tick_table_writes/")))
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
