#!/usr/bin/python3
"""Draws PNG figures from figure-shaped CSVs, as a figure spec (configs/figures/*.json) describes them.

A CSV has one header row of snake_case names whose last part is the unit (x_m, q1_rad, t_switched_us,
fx_n, rho_pct); every row is one sample. A spec is JSON:

  {
    "figures": [                       # one PNG each; figures that share panels share a spec
      {"csv": "finger_fig2.csv", "png": "finger_fig2.png", "caption": "Fig. 2. ...",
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
    ]
  }

Usage: tools/plot.py SPEC [--dir DIR]: reads each figure's CSV from DIR and writes its PNG there.
Exit 2, with the spec, key and value named, on a bad spec or a CSV that lacks a column.
"""
import argparse
import csv
import json
import math
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402 (the backend must be chosen first)

# Unit suffix -> (what the axis says, dimension, factor to the SI unit of that dimension).
UNITS = {
    "m": ("m", "length", 1.0),
    "mm": ("mm", "length", 1e-3),
    "rad": ("rad", "angle", 1.0),
    "deg": ("deg", "angle", math.pi / 180),
    "s": ("s", "time", 1.0),
    "ms": ("ms", "time", 1e-3),
    "us": ("µs", "time", 1e-6),
    "n": ("N", "force", 1.0),
    "nm": ("N m", "torque", 1.0),
    "mps": ("m/s", "velocity", 1.0),
    "radps": ("rad/s", "angular velocity", 1.0),
    "pct": ("%", "ratio", 1.0),
}

FIGURE_KEYS = {"csv", "png", "caption", "panels"}
PANEL_KEYS = {"title", "x", "y", "labels", "xlabel", "ylabel", "unit", "relative", "x_unit", "xscale", "yscale", "hlines",
              "vlines"}
SPEC_KEYS = {"figures", "layout", "panels"}


class SpecError(Exception):
    pass


def split_unit(column):
    """'t_msdls_us' -> ('t msdls', 'us'); a name without a known unit suffix has none."""
    stem, _, suffix = column.rpartition("_")
    if stem and suffix.lower() in UNITS:
        return stem.replace("_", " "), suffix.lower()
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


def draw_panel(ax, panel, columns, where, path):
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
    for name, label in zip(ys, labels):
        y = convert(column(columns, name, f"{where}.y", path), split_unit(name)[1], panel.get("unit"), f"{where}.unit")
        if panel.get("relative", False):
            y = [value - y[0] for value in y]
        ax.plot(x, y, label=label)
    for line in panel.get("hlines", []):
        check_keys(line, {"y", "label"}, f"{where}.hlines", required=("y",))
        ax.axhline(line["y"], color="grey", linestyle="--", linewidth=0.8, label=line.get("label"))
    for line in panel.get("vlines", []):
        check_keys(line, {"x", "label"}, f"{where}.vlines", required=("x",))
        ax.axvline(line["x"], color="grey", linestyle=":", linewidth=0.8, label=line.get("label"))
    ax.set_xscale(panel.get("xscale", "linear"))
    ax.set_yscale(panel.get("yscale", "linear"))
    ax.set_xlabel(axis_label([panel["x"]], panel.get("x_unit"), panel.get("xlabel")))
    ax.set_ylabel(axis_label(ys, panel.get("unit"), panel.get("ylabel")))
    ax.set_title(panel.get("title", ""), fontsize=10, wrap=True)
    ax.grid(True, linewidth=0.3)
    if any(labels) or any("label" in line for line in panel.get("hlines", []) + panel.get("vlines", [])):
        ax.legend(fontsize=8)


def draw_figure(figure, spec, directory, where):
    check_keys(figure, FIGURE_KEYS, where, required=("csv", "png", "caption"))
    panels = figure.get("panels", spec.get("panels"))
    if not panels:
        raise SpecError(f"{where}: no panels (give 'panels' in the figure or the spec)")
    rows, cols = spec.get("layout", [len(panels), 1])
    if rows * cols < len(panels):
        raise SpecError(f"{where}: layout {rows} x {cols} holds fewer than {len(panels)} panels")
    path = os.path.join(directory, figure["csv"])
    columns = read_csv(path)
    fig, axes = plt.subplots(rows, cols, figsize=(5.5 * cols, 3.6 * rows + 0.8), squeeze=False)
    for index, panel in enumerate(panels):
        draw_panel(axes.flat[index], panel, columns, f"{where}.panels[{index}]", path)
    for ax in list(axes.flat)[len(panels):]:
        ax.set_visible(False)
    fig.suptitle(figure["caption"], wrap=True)
    fig.tight_layout()
    png = os.path.join(directory, figure["png"])
    fig.savefig(png, dpi=100)
    plt.close(fig)
    return png


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("spec", help="figure spec (JSON), e.g. configs/figures/finger_fig2_3.json")
    parser.add_argument("--dir", default="out/figures", help="where the CSVs are and the PNGs go")
    args = parser.parse_args()
    try:
        with open(args.spec) as f:
            spec = json.load(f)
        check_keys(spec, SPEC_KEYS, args.spec, required=("figures",))
        for index, figure in enumerate(spec["figures"]):
            print(draw_figure(figure, spec, args.dir, f"{args.spec}: figures[{index}]"))
    except (OSError, ValueError, SpecError) as e:
        print(f"plot.py: {e}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
