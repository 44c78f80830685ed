#!/usr/bin/python3
"""Draws PNG figures from the CSV tables of handarm: a run's tables against time, or figures as a spec describes them.

  tools/plot.py run RUN_DIR [--table state] [--y 'q_*' ...] [--output PNG]   (handarm-run plot)
      the table's number columns (or those the --y names or shell patterns match) against t_s, one panel
      per unit; PNG default RUN_DIR/<table>.png
  tools/plot.py quick CSV --x COLUMN --y COLUMN [--group COLUMN ...] --output PNG   (handarm-run sweep --plot)
      one curve per value of the --group columns
  tools/plot.py SPEC RUN_DIR ...   the spec's figures, the i-th from the i-th run folder's figure.csv (or
      the figure's "table"), each PNG into its run folder
  tools/plot.py SPEC [--dir DIR]   the spec's figures from the CSVs its figures name, in DIR

A CSV has one header row of snake_case names whose last one or two parts are the unit (x_m, q_joint1_rad,
qd_joint1_rad_s, t_switched_us, fx_n, rho_pct; UNITS below); every row is one sample. Each plot prints
what it drew. A spec is JSON:

  {
    "figures": [                       # one PNG each; figures that share panels share a spec
      {"csv": "finger_fig2.csv", "png": "finger_fig2.png", "caption": "Fig. 2. ...",
       "table": "figure",               # with run folders: the table read (default figure, the csv key unused)
       "panels": [...]}                # optional: overrides the spec's panels for this figure
    ],
    "layout": [2, 2],                  # optional rows, columns (default: one row per panel)
    "panels": [                        # one per sub-figure of the paper
      {"title": "fingertip trajectory in x-axis",
       "x": "iteration", "y": ["x_m"],
       "labels": ["x"],                # optional legend entries, one per y column
       "xlabel": "Δx_max", "ylabel": "x",  # optional quantity names (the unit is appended)
       "unit": "mm",                   # optional: show y in this unit (converted from the columns' unit)
       "relative": true,               # optional: each y column less its first value (change from the start)
       "x_unit": "mm", "xscale": "log", "yscale": "linear",
       "hlines": [{"y": 0}], "vlines": [{"x": 15, "label": "paper: crossover"}]}
    ],
    "settings": {...}                  # optional: what the figures are made with and the limits of the claims
  }                                    # checked on them (read by tools/*_figures.sh and tests/reproduce; ignored here)

A panel whose curves are all round-off (nonzero, but at most ROUND_OFF of the largest value of the same
dimension in the figure, e.g. the fingertip's z of 1e-14 mm beside x, y of 90 mm) draws no curve: it says
"round-off" and the largest magnitude instead, and the plot prints so.

Exit 2, with the spec, file, key or value named, on a bad spec, a missing table or a CSV that lacks a column.
"""
import argparse
import csv
import fnmatch
import json
import math
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402 (the backend must be chosen first)

# The unit suffixes of the data vocabulary (docs/data.md): a column is <what it holds>_<unit>, the unit the
# last one or two parts of the name, the longest match winning (qd_joint1_rad_s is in rad/s, not s).
# Suffix -> (what the axis says, dimension, factor to the SI unit of that dimension); "ms" is only a
# unit to show ("unit": "ms").
UNITS = {
    "s": ("s", "time", 1.0),
    "ms": ("ms", "time", 1e-3),
    "us": ("µs", "time", 1e-6),
    "m": ("m", "length", 1.0),
    "mm": ("mm", "length", 1e-3),
    "rad": ("rad", "angle", 1.0),
    "deg": ("deg", "angle", math.pi / 180),
    "rad_s": ("rad/s", "angular velocity", 1.0),
    "m_s": ("m/s", "velocity", 1.0),
    "n": ("N", "force", 1.0),
    "nm": ("N m", "torque", 1.0),
    "bytes": ("bytes", "size", 1.0),
    "pct": ("%", "ratio", 0.01),
    "ratio": ("ratio", "ratio", 1.0),
    "count": ("count", "count", 1.0),
}

FIGURE_KEYS = {"csv", "table", "png", "caption", "panels"}
PANEL_KEYS = {"title", "x", "y", "labels", "xlabel", "ylabel", "unit", "relative", "x_unit", "xscale", "yscale", "hlines",
              "vlines"}
SPEC_KEYS = {"figures", "layout", "panels", "settings"}
# Values this small against the figure's largest of the same dimension are a computation's round-off, not data
# (a double carries 16 digits; 1e-9 leaves room for the round-off of many iterations).
ROUND_OFF = 1e-9


class SpecError(Exception):
    pass


def split_unit(column):
    """'qd_joint1_rad_s' -> ('qd joint1', 'rad_s'), 't_s' -> ('t', 's'); a name without a unit suffix has none."""
    parts = column.split("_")
    for length in (2, 1):
        if len(parts) > length:
            suffix = "_".join(parts[-length:]).lower()
            if suffix in UNITS:
                return " ".join(parts[:-length]), suffix
    return column.replace("_", " "), None


def convert(values, unit, shown, where):
    """Values in `unit` converted to the unit `shown` (same dimension)."""
    if shown is None or shown == unit:
        return values
    if unit is None or shown not in UNITS or UNITS[shown][1] != UNITS[unit][1]:
        raise SpecError(f"{where}: cannot show {unit or 'a unitless column'} in '{shown}'")
    factor = UNITS[unit][2] / UNITS[shown][2]
    return [v * factor for v in values]


def read_csv(path):
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    if not rows:
        raise SpecError(f"{path}: empty")
    header, body = rows[0], rows[1:]
    columns = {name: [] for name in header}
    for line, row in enumerate(body, start=2):
        if len(row) != len(header):
            raise SpecError(f"{path}:{line}: {len(row)} fields, the header has {len(header)}")
        for name, text in zip(header, row):
            try:
                columns[name].append(float(text))
            except ValueError:
                raise SpecError(f"{path}:{line}: column '{name}' holds '{text}', not a number") from None
    return columns


def column(columns, name, where, path):
    if name not in columns:
        raise SpecError(f"{where}: column '{name}' is not in {path} (it has: {', '.join(columns)})")
    return columns[name]


def check_keys(item, allowed, where, required=()):
    if not isinstance(item, dict):
        raise SpecError(f"{where}: expected an object")
    unknown = sorted(set(item) - allowed)
    if unknown:
        raise SpecError(f"{where}: unknown key '{unknown[0]}' (known: {', '.join(sorted(allowed))})")
    for key in required:
        if key not in item:
            raise SpecError(f"{where}: '{key}' is required")


def axis_label(names, shown, quantity):
    """'x (mm)': the quantity (by default the columns' common name, none when they differ) and the unit."""
    stems = {split_unit(n)[0] for n in names}
    units = {split_unit(n)[1] for n in names}
    unit = shown or units.pop()
    text = quantity or (stems.pop() if len(stems) == 1 else "")
    if unit is None:
        return text
    return f"{text} ({UNITS[unit][0]})".strip()


def panel_values(panel, columns, where, path):
    """The panel's y columns: (name, values in the shown unit, the shown unit), `relative` applied."""
    ys = panel["y"] if isinstance(panel["y"], list) else [panel["y"]]
    curves = []
    for name in ys:
        unit = split_unit(name)[1]
        y = convert(column(columns, name, f"{where}.y", path), unit, panel.get("unit"), f"{where}.unit")
        if panel.get("relative", False):
            y = [value - y[0] for value in y]
        curves.append((name, y, panel.get("unit") or unit))
    return curves


def largest_si(curves):
    """{dimension: the largest magnitude in SI units} over (name, values, unit) curves."""
    largest = {}
    for _, values, unit in curves:
        if unit in UNITS and values:
            dimension = UNITS[unit][1]
            largest[dimension] = max(largest.get(dimension, 0.0), max(abs(v) for v in values) * UNITS[unit][2])
    return largest


def round_off(curves, scale):
    """The largest magnitude of the curves (shown unit) if all of them are round-off against `scale`, else None."""
    unit = curves[0][2]
    if unit not in UNITS:
        return None
    largest = max((abs(v) for _, values, _ in curves for v in values), default=0.0)
    dimension_scale = scale.get(UNITS[unit][1], 0.0)
    return largest if 0 < largest * UNITS[unit][2] <= ROUND_OFF * dimension_scale else None


def draw_panel(ax, panel, columns, where, path, scale):
    """Draws one panel; returns a note when its curves are round-off (and not drawn), else None."""
    check_keys(panel, PANEL_KEYS, where, required=("x", "y"))
    ys = panel["y"] if isinstance(panel["y"], list) else [panel["y"]]
    labels = panel.get("labels", [None] * len(ys))
    if len(labels) != len(ys):
        raise SpecError(f"{where}.labels: {len(labels)} labels for {len(ys)} y columns")
    y_units = {split_unit(name)[1] for name in ys}
    if len(y_units) != 1:
        raise SpecError(f"{where}.y: the columns have different units ({', '.join(map(str, y_units))})")
    x_unit = split_unit(panel["x"])[1]
    x = convert(column(columns, panel["x"], f"{where}.x", path), x_unit, panel.get("x_unit"), f"{where}.x_unit")
    curves = panel_values(panel, columns, where, path)
    noise = round_off(curves, scale)
    if noise is None:
        for (_, y, _), label in zip(curves, labels):
            ax.plot(x, y, label=label)
    else:
        labels = [None] * len(ys)
        text = f"round-off: |values| ≤ {noise:.1e} {UNITS[curves[0][2]][0]}"
        ax.text(0.5, 0.5, text + "\n(zero up to the computation's precision)", transform=ax.transAxes,
                ha="center", va="center")
        ax.set_xlim(min(x), max(x))
    for line in panel.get("hlines", []):
        check_keys(line, {"y", "label"}, f"{where}.hlines", required=("y",))
        ax.axhline(line["y"], color="grey", linestyle="--", linewidth=0.8, label=line.get("label"))
    for line in panel.get("vlines", []):
        check_keys(line, {"x", "label"}, f"{where}.vlines", required=("x",))
        ax.axvline(line["x"], color="grey", linestyle=":", linewidth=0.8, label=line.get("label"))
    ax.set_xscale(panel.get("xscale", "linear"))
    ax.set_yscale(panel.get("yscale", "linear"))
    if noise is not None:
        ax.set_yticks([])
    ax.set_xlabel(axis_label([panel["x"]], panel.get("x_unit"), panel.get("xlabel")))
    ax.set_ylabel(axis_label(ys, panel.get("unit"), panel.get("ylabel")))
    ax.set_title(panel.get("title", ""), fontsize=10, wrap=True)
    ax.grid(True, linewidth=0.3)
    if any(labels) or any("label" in line for line in panel.get("hlines", []) + panel.get("vlines", [])):
        ax.legend(fontsize=8)
    if noise is not None:
        return f"{where} ({panel.get('title', '')}): {text}, not drawn"
    return None


def draw_figure(figure, spec, csv_path, png, where):
    check_keys(figure, FIGURE_KEYS, where, required=("png", "caption"))
    panels = figure.get("panels", spec.get("panels"))
    if not panels:
        raise SpecError(f"{where}: no panels (give 'panels' in the figure or the spec)")
    rows, cols = spec.get("layout", [len(panels), 1])
    if rows * cols < len(panels):
        raise SpecError(f"{where}: layout {rows} x {cols} holds fewer than {len(panels)} panels")
    columns = read_csv(csv_path)
    fig, axes = plt.subplots(rows, cols, figsize=(5.5 * cols, 3.6 * rows + 0.8), squeeze=False)
    scale = {}
    for index, panel in enumerate(panels):
        check_keys(panel, PANEL_KEYS, f"{where}.panels[{index}]", required=("x", "y"))
        for dimension, value in largest_si(panel_values(panel, columns, f"{where}.panels[{index}]", csv_path)).items():
            scale[dimension] = max(scale.get(dimension, 0.0), value)
    notes = []
    for index, panel in enumerate(panels):
        note = draw_panel(axes.flat[index], panel, columns, f"{where}.panels[{index}]", csv_path, scale)
        if note:
            notes.append(note)
    for ax in list(axes.flat)[len(panels):]:
        ax.set_visible(False)
    fig.suptitle(figure["caption"], wrap=True)
    fig.tight_layout()
    fig.savefig(png, dpi=100)
    plt.close(fig)
    return "\n".join([png] + [f"  {note}" for note in notes])


def draw_spec(spec_path, run_dirs, directory):
    with open(spec_path) as f:
        spec = json.load(f)
    check_keys(spec, SPEC_KEYS, spec_path, required=("figures",))
    figures = spec["figures"]
    if run_dirs and len(run_dirs) != len(figures):
        raise SpecError(f"{spec_path}: {len(figures)} figures, so {len(figures)} run folders (one each), "
                        f"not {len(run_dirs)}")
    for index, figure in enumerate(figures):
        where = f"{spec_path}: figures[{index}]"
        check_keys(figure, FIGURE_KEYS, where, required=("png", "caption"))
        if run_dirs:
            csv_path = table_path(run_dirs[index], figure.get("table", "figure"))
            png = os.path.join(run_dirs[index], figure["png"])
        else:
            check_keys(figure, FIGURE_KEYS, where, required=("csv",))
            csv_path, png = os.path.join(directory, figure["csv"]), os.path.join(directory, figure["png"])
        print(draw_figure(figure, spec, csv_path, png, where))


def table_path(run_dir, table):
    """RUN_DIR/<table>.csv, or a SpecError naming the folder's tables."""
    if not os.path.isdir(run_dir):
        raise SpecError(f"{run_dir}: not a run folder (no such directory)")
    path = os.path.join(run_dir, table if table.endswith(".csv") else table + ".csv")
    if not os.path.isfile(path):
        tables = sorted(name[:-4] for name in os.listdir(run_dir) if name.endswith(".csv"))
        raise SpecError(f"{run_dir}: no table '{table}' (its tables: {', '.join(tables) or 'none'})")
    return path


def read_table(path):
    """The header and the columns of any table: a cell is a float, or its text; '' is None."""
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    if not rows:
        raise SpecError(f"{path}: empty (no header)")
    header = rows[0]
    columns = {name: [] for name in header}
    for line, row in enumerate(rows[1:], start=2):
        if len(row) != len(header):
            raise SpecError(f"{path}:{line}: {len(row)} fields, the header has {len(header)}")
        for name, text in zip(header, row):
            try:
                columns[name].append(float(text) if text != "" else None)
            except ValueError:
                columns[name].append(text)
    return header, columns


def numeric(values):
    return all(v is None or isinstance(v, float) for v in values) and any(v is not None for v in values)


def chosen_columns(header, columns, patterns, path, exclude):
    """The number columns the patterns name or match (every number column but `exclude` without any)."""
    numbers = [name for name in header if numeric(columns[name]) and name not in exclude]
    if not patterns:
        if not numbers:
            raise SpecError(f"{path}: no number column to draw")
        return numbers
    chosen = []
    for pattern in patterns:
        matched = [name for name in numbers if fnmatch.fnmatchcase(name, pattern)]
        if not matched:
            raise SpecError(f"{path}: --y '{pattern}' matches no number column (its number columns: "
                            f"{', '.join(numbers) or 'none'})")
        chosen += [name for name in matched if name not in chosen]
    return chosen


def plot_run(args):
    """handarm-run plot: the table's columns against t_s, one panel per unit."""
    path = table_path(args.run_dir, args.table)
    header, columns = read_table(path)
    if "t_s" not in columns or not numeric(columns["t_s"]):
        raise SpecError(f"{path}: no t_s column (simulated time) to draw against")
    chosen = chosen_columns(header, columns, args.y, path, {"t_s", "tick", "wall_time_s"})
    units = []
    for name in chosen:
        if split_unit(name)[1] not in units:
            units.append(split_unit(name)[1])
    fig, axes = plt.subplots(len(units), 1, figsize=(8, 2.6 * len(units) + 0.8), squeeze=False, sharex=True)
    for ax, unit in zip(axes.flat, units):
        names = [name for name in chosen if split_unit(name)[1] == unit]
        for name in names:
            points = [(t, v) for t, v in zip(columns["t_s"], columns[name]) if t is not None and v is not None]
            ax.plot([t for t, _ in points], [v for _, v in points], label=name)
        ax.set_ylabel(UNITS[unit][0] if unit else "(no unit)")
        ax.grid(True, linewidth=0.3)
        if len(names) <= 12:
            ax.legend(fontsize=7, loc="best")
    axes.flat[-1].set_xlabel(axis_label(["t_s"], None, "simulated time"))
    fig.suptitle(path, fontsize=9)
    fig.tight_layout()
    png = args.output or os.path.join(args.run_dir, os.path.splitext(os.path.basename(path))[0] + ".png")
    fig.savefig(png, dpi=100)
    plt.close(fig)
    print(f"plot.py: {png}: {len(chosen)} curves of {path} against t_s: {', '.join(chosen)}")


def plot_quick(args):
    """One column against another (numbers, or texts in their order), one curve per value of the groups."""
    header, columns = read_table(args.csv)
    for name in [args.x, args.y] + args.group:
        if name not in columns:
            raise SpecError(f"{args.csv}: no column '{name}' (its columns: {', '.join(header)})")
    if not numeric(columns[args.y]):
        raise SpecError(f"{args.csv}: column '{args.y}' holds no numbers")
    xs = columns[args.x]
    categorical = not numeric(xs)
    categories = list(dict.fromkeys(str(x) for x in xs))
    curves = {}
    for row in range(len(xs)):
        if columns[args.y][row] is None or xs[row] is None:
            continue
        key = ", ".join(f"{g}={columns[g][row]:g}" if isinstance(columns[g][row], float) else f"{g}={columns[g][row]}"
                        for g in args.group)
        x = categories.index(str(xs[row])) if categorical else xs[row]
        curves.setdefault(key, []).append((x, columns[args.y][row]))
    fig, ax = plt.subplots(figsize=(6.5, 4.2))
    for key, points in curves.items():
        points.sort()
        ax.plot([x for x, _ in points], [y for _, y in points], marker="o", label=key or None)
    if categorical:
        ax.set_xticks(range(len(categories)))
        ax.set_xticklabels(categories)
    ax.set_xlabel(args.x if categorical else axis_label([args.x], None, args.x))
    ax.set_ylabel(axis_label([args.y], None, None))
    ax.grid(True, linewidth=0.3)
    if args.group:
        ax.legend(fontsize=8)
    ax.set_title(args.csv, fontsize=9)
    fig.tight_layout()
    fig.savefig(args.output, dpi=100)
    plt.close(fig)
    print(f"plot.py: {args.output}: {len(curves)} curves of {args.y} against {args.x}")


def main():
    modes = {"run": plot_run, "quick": plot_quick}
    if len(sys.argv) > 1 and sys.argv[1] in modes:
        parser = argparse.ArgumentParser(prog=f"plot.py {sys.argv[1]}", description=__doc__.split("\n")[0])
        if sys.argv[1] == "run":
            parser.add_argument("run_dir", help="a run's output folder")
            parser.add_argument("--table", default="state", help="the table (state, command, force, ...)")
            parser.add_argument("--y", action="append", default=[], help="a column or shell pattern (repeatable)")
            parser.add_argument("--output", help="the PNG (default RUN_DIR/<table>.png)")
        else:
            parser.add_argument("csv")
            parser.add_argument("--x", required=True)
            parser.add_argument("--y", required=True)
            parser.add_argument("--group", action="append", default=[])
            parser.add_argument("--output", required=True)
        args = parser.parse_args(sys.argv[2:])
        draw = lambda: modes[sys.argv[1]](args)  # noqa: E731
    else:
        parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
        parser.add_argument("spec", help="figure spec (JSON), e.g. configs/figures/finger_fig2_3.json")
        parser.add_argument("run_dirs", nargs="*", help="run folders, one per figure of the spec")
        parser.add_argument("--dir", default="out/figures", help="without run folders: where the CSVs are and the "
                            "PNGs go")
        args = parser.parse_args()
        draw = lambda: draw_spec(args.spec, args.run_dirs, args.dir)  # noqa: E731
    try:
        draw()
    except (OSError, ValueError, SpecError) as e:
        print(f"plot.py: {e}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
