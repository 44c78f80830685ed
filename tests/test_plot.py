#!/usr/bin/python3
"""tools/plot.py: the units read from column names by the data vocabulary (longest suffix wins), the quick
plot of a run folder's table (the PNG written and not blank, the curves it drew named), a figure spec
drawn from a run folder, and exit 2 with a clear message for a missing table or a pattern matching no column.

Usage: test_plot.py PLOT_PY
"""
import importlib.util
import json
import os
import subprocess
import sys
import tempfile

import matplotlib.image

PLOT = sys.argv[1]
spec = importlib.util.spec_from_file_location("plot", PLOT)
plot = importlib.util.module_from_spec(spec)
spec.loader.exec_module(plot)
failures = []


def expect(condition, what):
    if not condition:
        failures.append(what)
        print(f"FAILED: {what}", file=sys.stderr)


# The vocabulary's suffixes: the last one or two parts of the name, the longest match winning.
for column, expected in [
        ("t_s", ("t", "s")), ("wall_time_s", ("wall time", "s")), ("q_joint1_rad", ("q joint1", "rad")),
        ("qd_joint1_rad_s", ("qd joint1", "rad_s")), ("qd1_rad_s", ("qd1", "rad_s")),
        ("qd_slider_m_s", ("qd slider", "m_s")), ("tau_joint1_nm", ("tau joint1", "nm")),
        ("tau_slider_n", ("tau slider", "n")), ("s1_fx_n", ("s1 fx", "n")), ("f_x_N", ("f x", "n")),
        ("x1_d_m", ("x1 d", "m")), ("t_switched_us", ("t switched", "us")), ("rho_pct", ("rho", "pct")),
        ("alpha1_ratio", ("alpha1", "ratio")), ("dropped_count", ("dropped", "count")),
        ("log_bytes", ("log", "bytes")), ("angle_deg", ("angle", "deg")), ("x_mm", ("x", "mm")),
        ("tick", ("tick", None)), ("run_id", ("run id", None)), ("behaviour_name", ("behaviour name", None))]:
    expect(plot.split_unit(column) == expected, f"split_unit({column!r}) = {plot.split_unit(column)}, not {expected}")
# A joint velocity is no time: showing it in ms is refused, in rad/s it stays.
try:
    plot.convert([1.0], "rad_s", "ms", "panel.unit")
    expect(False, "rad/s shown in ms was not refused")
except plot.SpecError as e:
    expect(str(e) == "panel.unit: cannot show rad_s in 'ms'", f"the refusal says {e}")
expect(plot.convert([1.0], "rad", "deg", "u")[0] > 57.29, "rad -> deg")
expect(abs(plot.convert([50.0], "pct", "ratio", "u")[0] - 0.5) < 1e-12, "pct -> ratio")
expect(plot.axis_label(["qd_joint1_rad_s"], None, None) == "qd joint1 (rad/s)", plot.axis_label(["qd_joint1_rad_s"],
                                                                                                None, None))


def run(*arguments):
    return subprocess.run(["/usr/bin/python3", PLOT, *arguments], capture_output=True, text=True)


def blank(path):
    pixels = matplotlib.image.imread(path)
    return pixels.min() == pixels.max()


with tempfile.TemporaryDirectory() as folder:
    run_dir = os.path.join(folder, "run")
    os.mkdir(run_dir)
    with open(os.path.join(run_dir, "state.csv"), "w") as f:
        f.write("t_s,run_id,tick,q_joint1_rad,q_joint2_rad,qd_joint1_rad_s,tau_joint1_nm\n")
        for k in range(20):
            f.write(f"{k * 0.005},r-1,{k},{0.1 * k},{-0.05 * k},{0.1 / 0.005},{0.01 * k * k}\n")
    with open(os.path.join(run_dir, "figure.csv"), "w") as f:
        f.write("t_s,x_m,xd_m\n0,0,0.1\n0.005,0.05,0.1\n0.01,0.09,0.1\n")

    r = run("run", run_dir, "--y", "q_*")
    png = os.path.join(run_dir, "state.png")
    expect(r.returncode == 0, f"plot run: exit {r.returncode}: {r.stderr}")
    expect(r.stdout == f"plot.py: {png}: 2 curves of {run_dir}/state.csv against t_s: q_joint1_rad, q_joint2_rad\n",
           f"plot run says {r.stdout!r}")
    expect(os.path.isfile(png) and not blank(png), "state.png is missing or blank")
    r = run("run", run_dir, "--output", os.path.join(folder, "all.png"))
    expect(r.returncode == 0 and "4 curves" in r.stdout and "qd_joint1_rad_s, tau_joint1_nm" in r.stdout,
           f"every number column but t_s and tick: {r.stdout!r} {r.stderr!r}")

    r = run("run", run_dir, "--table", "command")
    expect(r.returncode == 2 and r.stderr == f"plot.py: {run_dir}: no table 'command' (its tables: figure, state)\n",
           f"a missing table: exit {r.returncode}, {r.stderr!r}")
    r = run("run", run_dir, "--y", "qdd_*")
    expect(r.returncode == 2 and r.stderr == f"plot.py: {run_dir}/state.csv: --y 'qdd_*' matches no number column "
           "(its number columns: q_joint1_rad, q_joint2_rad, qd_joint1_rad_s, tau_joint1_nm)\n",
           f"no matching column: exit {r.returncode}, {r.stderr!r}")
    r = run("run", os.path.join(folder, "none"))
    expect(r.returncode == 2 and "none: not a run folder" in r.stderr, f"no folder: {r.stderr!r}")

    # A figure spec on a run folder: its figure.csv, the PNG into the folder.
    spec_path = os.path.join(folder, "spec.json")
    with open(spec_path, "w") as f:
        json.dump({"figures": [{"png": "tip.png", "caption": "tip"}],
                   "panels": [{"x": "t_s", "y": ["x_m", "xd_m"], "unit": "mm"}]}, f)
    r = run(spec_path, run_dir)
    expect(r.returncode == 0 and r.stdout == os.path.join(run_dir, "tip.png") + "\n", f"spec on a run: {r.stderr!r}")
    expect(os.path.isfile(os.path.join(run_dir, "tip.png")) and not blank(os.path.join(run_dir, "tip.png")),
           "tip.png missing or blank")
    r = run(spec_path, run_dir, run_dir)
    expect(r.returncode == 2 and "1 figures, so 1 run folders (one each), not 2" in r.stderr, r.stderr)

sys.exit(1 if failures else 0)
