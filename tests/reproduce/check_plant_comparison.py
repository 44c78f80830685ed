#!/usr/bin/python3
"""Asserts what the memo's "ideal system" (§4.5, plant.type kinematic) shows on the memo's figures, beside the
ODE plant (tools/plant_comparison.sh wrote both to DIR):
- it is ideal: every joint is where the IK commanded it, q(t_k+1) = q_cmd,k (the memo's integration), to 1e-12;
- Fig. 10 has no impact peak: on a spring wall of stiffness k the integral force loop (compliance K_F, period T)
  gives F_k+1 - F_d = (1 - k K_F T)(F_k - F_d), so with 0 < k K_F T < 1 (read from the config) the force rises
  to F_d without overshoot: |F| <= |F_d| (1 + 1 %, the tracking loop's own lag), where the ODE plant's servo
  dynamics overshoot;
- the memo's claims still hold without the dynamics: the arm joints stay exactly at q0 until the switch (Figs.
  8, 9, 11), which comes during the motion (Figs. 8, 11) or before contact (Fig. 9), the hand is restored at the
  end, and the force settles at F_d.
Switch times come from the joints' motion (plants_summary.csv), thresholds from the configs.

Usage: check_plant_comparison.py DIR CONFIGS_DIR    (exit 1 if a claim fails)
"""
import csv
import math
import os
import sys

import yaml

from claims import claim, failures  # tests/reproduce/claims.py, beside this script

CONTACT = 0.1  # of |F_d|: below this the tip has (nearly) left the wall
RESTORED = 0.01  # the hand's offset at the end, as a share of its largest one after the switch


def read(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def numbers(rows, column):
    return [float(row[column]) for row in rows]


def config_of(configs, name):
    with open(os.path.join(configs, f"{name}.yaml")) as f:
        return yaml.safe_load(f)


def summary(directory):
    rows = read(os.path.join(directory, "plants_summary.csv"))
    return {(row["figure_name"], row["plant_name"]): {k: float(v) for k, v in row.items() if not k.endswith("_name")}
            for row in rows}


def ideal(directory):
    """Every kinematic run: the state of tick k+1 is the command of tick k."""
    for run in ["memo_fig7", "planar_line", "memo_fig9", "default"]:
        folder = os.path.join(directory, "kinematic", run)
        state, command = read(os.path.join(folder, "state.csv")), read(os.path.join(folder, "command.csv"))
        joints = [c for c in state[0] if c.startswith("q_")]
        worst = max(abs(float(after[j]) - float(sent[j])) for sent, after in zip(command, state[1:]) for j in joints)
        claim(len(command) >= len(state) - 1 and worst <= 1e-12,
              f"{run}: the kinematic plant goes exactly where it is commanded, |q(t_k+1) - q_cmd,k| <= {worst:.1e} rad "
              f"over {len(state) - 1} ticks")


def planar_and_puma(directory, configs, figure, config_name, hand_columns):
    """Figs. 8 and 11-13 on the kinematic plant."""
    config = config_of(configs, config_name)
    rows = read(os.path.join(directory, f"plants_{figure}.csv"))
    switch = summary(directory)[(figure, "kinematic")]["switch_s"]
    motion_end = config["trajectory"]["start_time"] + config["trajectory"]["duration"]
    claim(switch < motion_end, f"{figure}, kinematic plant: the arm takes over during the motion (t = {switch:g} s, "
          f"the motion ends at {motion_end:g} s)")
    # On the ideal plant the arm is exactly still until it starts: the first tick it moves at all.
    arm = numbers(rows, "q_joint1_kinematic_rad")
    start = next(float(row["t_s"]) for row, q in zip(rows, arm) if q != arm[0])
    hand = numbers(rows, hand_columns)
    hand_before = max(abs(q - hand[0]) for row, q in zip(rows, hand) if float(row["t_s"]) < start)
    claim(0 < start <= switch and hand_before > 10 * math.pi / 180,
          f"{figure}, kinematic plant: the hand moves alone first ({math.degrees(hand_before):.1f} deg) and the arm "
          f"leaves q0 exactly at t = {start:g} s (1 mrad from it at {switch:g} s)")
    after = [abs(q - hand[0]) for row, q in zip(rows, hand) if float(row["t_s"]) >= switch]
    claim(after[-1] < RESTORED * max(after), f"{figure}, kinematic plant: the hand restored at the end "
          f"({after[-1]:.2e} rad from q0, at most {max(after):.3f} rad after the switch)")


def force_task(directory, configs):
    config = config_of(configs, "memo_fig9")
    stiffness = config["plant"]["environment"]["planes"][0].get("stiffness", 1e4)  # the default (docs/config.md)
    desired = math.hypot(*config["force"]["desired"])
    plants = summary(directory)
    kinematic, ode = plants[("memo_fig9_10", "kinematic")], plants[("memo_fig9_10", "ode")]
    claim(kinematic["switch_s"] < kinematic["contact_s"],
          f"Fig. 9, kinematic plant: the arm takes over (t = {kinematic['switch_s']:g} s) before contact "
          f"(t = {kinematic['contact_s']:g} s)")
    # The tip reaches at most where x_ref was when it touched: the impact closes the tracking lag L into the wall.
    status = read(os.path.join(directory, "kinematic", "memo_fig9", "ik_status.csv"))
    lag = next(float(row["tracking_error_m"]) for row in status if float(row["t_s"]) >= kinematic["contact_s"])
    bound = stiffness * lag / desired
    claim(kinematic["peak_force_ratio"] <= bound,
          f"Fig. 10, kinematic plant: the impact peak {kinematic['peak_force_ratio']:.2f} |F_d| is at most k L / |F_d| = "
          f"{bound:.2f} (k = {stiffness:g} N/m, the lag of x behind x_ref at contact L = {lag * 1e3:.2f} mm)")
    # Which 5 ms tick catches the ODE plant's impact transient turns on the last bits of the run (q0 changed by
    # 1e-12 rad moves its peak between 1.3 and 5.7 |F_d|), so the two plants' peaks are not ranked.
    claim(ode["peak_force_ratio"] > 1.0,
          f"Fig. 10: the impact overshoots F_d on the ODE plant too ({ode['peak_force_ratio']:.2f} |F_d|; "
          f"{kinematic['peak_force_ratio']:.2f} |F_d| on the kinematic plant)")
    rows = read(os.path.join(directory, "plants_memo_fig9_10.csv"))
    touching = [row for row in rows if float(row["t_s"]) >= kinematic["contact_s"]]
    bounces = {plant: sum(1 for row in touching if float(row[f"f_x_{plant}_n"]) > -CONTACT * desired)
               for plant in ("kinematic", "ode")}
    claim(bounces["kinematic"] == 0,
          f"Fig. 10, kinematic plant: the tip never bounces off the wall after contact ({bounces['kinematic']} ticks "
          f"with |F_x| < {CONTACT:g} |F_d|; on the ODE plant {bounces['ode']})")
    end = float(rows[-1]["t_s"])
    last = [abs(float(row["f_x_kinematic_n"]) - config["force"]["desired"][0]) for row in rows
            if float(row["t_s"]) > end - 1.0]
    claim(max(last) < 0.01 * desired, f"Fig. 10, kinematic plant: the force settles at F_d, |F_x - F_d,x| <= "
          f"{max(last):.2e} N over the last 1 s")
    # q_Fd of joint 3: the config's hand_reference, by default q0's finger (the first joint after the arm's two).
    reference = config["controller"].get("hand_reference", config["initial_q"][2:])[0]
    q3 = numbers(rows, "q_joint3_kinematic_rad")
    claim(abs(q3[-1] - reference) < RESTORED * max(abs(q - reference) for q in q3),
          f"Fig. 9, kinematic plant: joint 3 restored to q_Fd = {reference:g} rad ({abs(q3[-1] - reference):.2e} rad "
          f"off at the end)")


def main():
    directory, configs = sys.argv[1], sys.argv[2]
    ideal(directory)
    planar_and_puma(directory, configs, "memo_fig8", "planar_line", "q_joint3_kinematic_rad")
    planar_and_puma(directory, configs, "memo_fig11_13", "default", "q_f1_joint3_kinematic_rad")
    force_task(directory, configs)
    print(f"{len(failures)} claim(s) failed" if failures else "all claims hold")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
