"""The memo's planar run (configs/planar_line.yaml, memo section 5, Figs. 6-8) in this process, with a plot.

    PYTHONPATH=build/python /usr/bin/python3 examples/planar_run.py OUT_DIR

Runs the config as handarm-run --inproc does (into OUT_DIR/planar_line), then draws the tip's path against
the line and the gains alpha1..3 over time into OUT_DIR/planar_line.png. Fails (exit 1) unless the run tracked
the line within the schedule's error bound (controller.schedule.max_error, 5 mm) and the schedule handed the
task from the finger to the arm (alpha1 from 1 to 0, alpha2 and alpha3 to 1) within the run."""
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

import handarm  # noqa: E402

CONFIGS = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "configs")


def main(out_dir):
    run = handarm.run(os.path.join(CONFIGS, "planar_line.yaml"), output=os.path.join(out_dir, "planar_line"))
    figure = run.figure
    figure_out = os.path.join(out_dir, "planar_line.png")
    fig, (path, gains) = plt.subplots(1, 2, figsize=(10, 4))
    path.plot(figure["xd_x_m"], figure["xd_y_m"], label="x_d")
    path.plot(figure["x_x_m"], figure["x_y_m"], "--", label="x")
    path.set_xlabel("x (m)")
    path.set_ylabel("y (m)")
    path.axis("equal")
    path.legend()
    for name in ("alpha1_ratio", "alpha2_ratio", "alpha3_ratio"):
        gains.plot(figure["t_s"], figure[name], label=name.split("_")[0])
    gains.set_xlabel("t (s)")
    gains.legend()
    fig.tight_layout()
    fig.savefig(figure_out)
    worst_mm = float(figure["error_mm"].max())
    handed_over = figure["alpha1_ratio"][0] == 1 and figure["alpha1_ratio"][-1] == 0 and \
        figure["alpha2_ratio"][-1] == 1 and figure["alpha3_ratio"][-1] == 1
    print(f"planar_line: {len(figure)} ticks, max tracking error {worst_mm:.3f} mm, finger -> arm: {handed_over}; "
          f"{figure_out}")
    if worst_mm > 5.0 or not handed_over or os.path.getsize(figure_out) == 0:
        print("planar_run: the run did not do what the memo's scheme does", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    if len(sys.argv) != 2:
        sys.exit("usage: planar_run.py OUT_DIR")
    sys.exit(main(sys.argv[1]))
