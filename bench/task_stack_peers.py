#!/usr/bin/python3
"""A stack of tasks, handarm's strict priorities beside pink's weighted QP (issue 29), on the same robot, task and
time step: configs/beyond/stack_whole_hand.yaml, the Puma 560 + Salisbury hand carrying a grasped object 3 cm
and turning it 0.15 rad in 2 s, with the three fingertips first, the palm's orientation second and the palm's
position third (which conflicts: the fingers cannot carry the object 3 cm within the grasp).

handarm: `handarm-run CONFIG --inproc` on the kinematic plant (q_{k+1} = q_k + T q̇_k, the memo's ideal system),
its step timed by the IK (ik_status.csv's solver_time_us: the controller's whole step, the stack included), twice:
- "handarm, pink's gains": as pink is set (below): level 1 one damped least-squares step a period (the fingertips'
  error corrected at once, as pink's FrameTask with gain 1), the lower levels' gains 1/T, stack_damping 0.03;
- "handarm, the config": as configs/beyond/stack_whole_hand.yaml has it, the memo's scheme as level 1 (eq. 11's
  Jacobian transpose with the matrix gain, which trails a moving goal: the method's lag, not the stack's).
pink (pin-pink, Pinocchio-based, one QP per step with daqp): FrameTasks for the fingertips (position), the palm's
orientation and the palm's position, weighted 100, 1 and 0.01 (pink has no strict priorities: a weight per task),
gain 1, pink's default limits (the URDF's joint and velocity limits), integrated with the same T from the same q0,
each step aiming at the next tick's goal as handarm's IK does; the goals are handarm's run's set-points
(setpoint.csv: the object's pose; the fingertips ride with it as a rigid grasp, the palm held where it starts).
solve_ik is timed alone.

All trajectories are judged by the same forward kinematics (Pinocchio's, in the worker): each fingertip's
position error, the palm's orientation error (rad) and position error (m) per tick, and the ticks x joints
outside the URDF's limits. pink runs in a bench-only venv (--venv, made and filled from the package registry with
the versions pinned below); without it the script says why and exits 1.

Usage: bench/task_stack_peers.py [--venv DIR] [--out FILE.json]
"""
import argparse
import csv
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
CONFIG = ROOT / "configs" / "beyond" / "stack_whole_hand.yaml"
URDF = ROOT / "configs" / "robots" / "puma560_salisbury.urdf"
TIPS = ["f1_tip", "f2_tip", "thumb_tip"]
PINK_PACKAGES = ["pin==4.1.0", "pin-pink==4.4.0", "qpsolvers==4.13.0", "daqp==0.11.0"]
PINK_WEIGHTS = {"tips": 100.0, "palm_orientation": 1.0, "palm_position": 0.01}
# handarm's variants: --set overrides of the config.
VARIANTS = {"handarm, pink's gains": ["controller.scheme=solver", "controller.solver=dls", "controller.stack[0].gain=200",
                                      "controller.stack[1].gain=200", "controller.stack_damping=0.03"],
            "handarm, the config": []}


def read_csv(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def handarm_run(handarm_run_binary, folder, overrides):
    """The run's joint names, q per tick, the object's goal per tick (position, rotation vector) and step times."""
    sets = [part for override in ["plant.type=kinematic", *overrides] for part in ("--set", override)]
    done = subprocess.run([handarm_run_binary, str(CONFIG), "--inproc", "--output", folder, *sets],
                          capture_output=True, text=True)
    if done.returncode != 0:
        sys.exit(f"task_stack_peers: handarm-run failed: {done.stderr.strip()}")
    state = read_csv(os.path.join(folder, "state.csv"))
    joints = [key[2:-4] for key in state[0] if key.startswith("q_") and key.endswith("_rad")]
    q = [[float(row[f"q_{j}_rad"]) for j in joints] for row in state]
    setpoints = {int(row["tick"]): row for row in read_csv(os.path.join(folder, "setpoint.csv"))}
    goals = [[float(setpoints[tick][f"xd_{axis}"]) for axis in ("x_m", "y_m", "z_m", "rx_rad", "ry_rad", "rz_rad")]
             for tick in range(len(state))]
    step_us = [float(row["solver_time_us"]) for row in read_csv(os.path.join(folder, "ik_status.csv"))]
    return joints, q, goals, step_us


def worker(data_path, out_path):
    """In the venv: pink's run of the same stack, and both runs judged by Pinocchio's forward kinematics."""
    import pinocchio as pin
    import pink
    from pink.tasks import FrameTask

    data = json.loads(Path(data_path).read_text())
    model = pin.buildModelFromUrdf(str(URDF))
    pin_joints = [model.names[i] for i in range(1, model.njoints)]
    order = [data["joints"].index(name) for name in pin_joints]  # pinocchio's q from handarm's
    dt = data["period"]

    def rotation(vector):
        return pin.exp3(np.asarray(vector))

    def frame(q, name):
        pin_data = model.createData()
        pin.framesForwardKinematics(model, pin_data, q)
        return pin_data.oMf[model.getFrameId(name)]

    q0 = np.asarray(next(iter(data["q"].values()))[0])[order]
    start = {name: frame(q0, name) for name in TIPS + ["palm"]}
    object0 = pin.SE3(rotation(data["goals"][0][3:]), np.asarray(data["goals"][0][:3]))
    in_object = {tip: object0.inverse() * start[tip] for tip in TIPS}  # the rigid grasp

    def tip_goals(goal):
        object_pose = pin.SE3(rotation(goal[3:]), np.asarray(goal[:3]))
        return {tip: object_pose * in_object[tip] for tip in TIPS}

    # pink: a weighted QP per step.
    tasks = {tip: FrameTask(tip, position_cost=PINK_WEIGHTS["tips"], orientation_cost=0.0) for tip in TIPS}
    palm_orientation = FrameTask("palm", position_cost=0.0, orientation_cost=PINK_WEIGHTS["palm_orientation"])
    palm_position = FrameTask("palm", position_cost=PINK_WEIGHTS["palm_position"], orientation_cost=0.0)
    palm_orientation.set_target(start["palm"])
    palm_position.set_target(start["palm"])
    configuration = pink.Configuration(model, model.createData(), q0)
    ticks = len(data["goals"])
    pink_q, solve_us = [q0.copy()], []
    for k in range(ticks - 1):
        for tip, goal in tip_goals(data["goals"][k + 1]).items():
            tasks[tip].set_target(goal)
        begin = time.perf_counter()
        velocity = pink.solve_ik(configuration, [*tasks.values(), palm_orientation, palm_position], dt, solver="daqp",
                                 safety_break=False)
        solve_us.append((time.perf_counter() - begin) * 1e6)
        configuration.integrate_inplace(velocity, dt)
        pink_q.append(configuration.q.copy())

    def judge(qs):
        tip_errors, orientation_errors, position_errors = [], [], []
        violations = 0
        for k, q in enumerate(qs):
            goals = tip_goals(data["goals"][k])
            tip_errors.append(max(np.linalg.norm(frame(q, tip).translation - goals[tip].translation) for tip in TIPS))
            palm = frame(q, "palm")
            orientation_errors.append(float(np.linalg.norm(pin.log3(start["palm"].rotation @ palm.rotation.T))))
            position_errors.append(float(np.linalg.norm(palm.translation - start["palm"].translation)))
            violations += int(np.sum(q < model.lowerPositionLimit - 1e-9) + np.sum(q > model.upperPositionLimit + 1e-9))
        return {"fingertip_error_m": tip_errors, "palm_orientation_error_rad": orientation_errors,
                "palm_position_error_m": position_errors, "limit_violations": violations}

    result = {name: judge([np.asarray(q)[order] for q in qs]) for name, qs in data["q"].items()}
    result.update({"pink": judge(pink_q), "pink_solve_us": solve_us, "pink_version": pink.__version__})
    Path(out_path).write_text(json.dumps(result))


def venv_python(venv):
    python = Path(venv) / "bin" / "python"
    if not python.exists() and subprocess.run([sys.executable, "-m", "venv", str(venv)]).returncode != 0:
        sys.exit(f"task_stack_peers: could not create the venv {venv}")
    installed = subprocess.run([str(python), "-m", "pip", "install", "-q", "--only-binary=:all:", *PINK_PACKAGES],
                               capture_output=True, text=True)
    if installed.returncode != 0:
        sys.exit(f"task_stack_peers: pip install {' '.join(PINK_PACKAGES)} failed: {installed.stderr.strip()[-300:]}")
    return str(python)


def summary(errors):
    return {"rms": float(np.sqrt(np.mean(np.square(errors)))), "max": float(np.max(errors))}


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--venv", default=str(ROOT / "build" / "bench" / "venv"))
    parser.add_argument("--handarm-run", default=str(ROOT / "build" / "bin" / "handarm-run"))
    parser.add_argument("--out", help="write the results as JSON here")
    parser.add_argument("--worker", nargs=2, metavar=("DATA", "OUT"), help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.worker:
        worker(*args.worker)
        return 0
    with tempfile.TemporaryDirectory() as folder:
        runs = {name: handarm_run(args.handarm_run, os.path.join(folder, f"run{k}"), overrides)
                for k, (name, overrides) in enumerate(VARIANTS.items())}
        joints, _, goals, _ = next(iter(runs.values()))
        data_path, out_path = os.path.join(folder, "data.json"), os.path.join(folder, "out.json")
        Path(data_path).write_text(json.dumps({"joints": joints, "goals": goals, "period": 0.005,
                                               "q": {name: run[1] for name, run in runs.items()}}))
        done = subprocess.run([venv_python(args.venv), str(Path(__file__).resolve()), "--worker", data_path, out_path],
                              capture_output=True, text=True)
        if done.returncode != 0:
            sys.exit(f"task_stack_peers: the pink worker failed: {done.stderr.strip()[-500:]}")
        judged = json.loads(Path(out_path).read_text())
    result = {"config": str(CONFIG.relative_to(ROOT)), "ticks": len(goals), "load": os.getloadavg()[0],
              "pink_version": judged["pink_version"], "pink_weights": PINK_WEIGHTS, "handarm_variants": VARIANTS,
              "step_us": {name: statistics.median(run[3]) for name, run in runs.items()}}
    result["step_us"]["pink"] = statistics.median(judged["pink_solve_us"])
    result["errors"] = {}
    for name in [*VARIANTS, "pink"]:
        result["errors"][name] = {task: summary(values) for task, values in judged[name].items()
                                  if task != "limit_violations"}
        result["errors"][name]["limit_violations"] = judged[name]["limit_violations"]
    text = json.dumps(result, indent=2)
    print(text)
    if args.out:
        Path(args.out).write_text(text + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
