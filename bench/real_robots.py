#!/usr/bin/python3
"""The arms and hands of example-robot-data 6.0.0 from Python: handarm beside Pinocchio and TRAC-IK at every tip
of every robot of tests/real_robots/robots.txt, in one run (issue 25's benchmark).

The robots, their tips (each chain of moving joints' deepest leaf link), the joints that move a tip and the
random in-limit configurations are those of tests/real_robots/test_example_robot_data.py, imported from it:
a tip's targets are Pinocchio's FK of the tip (6-D poses, for the finger tips too, as the tests solve them) at
the first N configurations of the tests' IK stream. Per tip:
- FK + Jacobian (6 x the model's joints) of the tip per call from Python: handarm's fastest documented call
  against Pinocchio's (bench/python_peers.py's calls, here on the robot);
- IK on the same targets with the default settings (no options: what a user gets), prepared per tip as TRAC-IK's
  solver is (`handarm.IkSolver(robot, tip).solve(T)`; the one call `handarm.ik(robot, tip, T)` is timed beside),
  TRAC-IK and Pinocchio's CLIK loop, each as bench/python_peers.py calls it for the Puma, from q = 0. A solve counts
  when Pinocchio's FK (tests/real_robots/pin_worker.py, mimic joints computed from their leaders) of the
  answer is within 1e-5 m and 1e-5 rad of the target and the joints that move the tip are within their
  limits (the others keep q = 0, which may lie outside theirs, as in the tests). Solved counts the first
  round's answers (one call per target); the times of handarm and TRAC-IK are each target's fastest of
  `--rounds` rounds (see timed_rounds), Pinocchio's of one round.
TRAC-IK (KDL's URDF parser) knows no mimic joints: a mimic joint on its chain is a joint of its own there, its
answer maps to the leader's value; where a leader and its mimic are both on the chain, the leader's own value is
taken and the check sees whether the pose holds. pytracik 0.0.3 reads the limits of a joint with a
<safety_controller> as [max(lower, 0), min(upper, 0)] (the Panda's arm held at 0): its chain's limits are set
to the URDF's <limit> values through its joint_limits setter.

One process per library and robot: handarm under Debian's /usr/bin/python3 (PYTHONPATH=build/python), Pinocchio
and the check in the tests' venv (HANDARM_REAL_ROBOTS_VENV, default build/venv: pin 4.1.0 and the robots),
TRAC-IK in bench/python_peers.py's bench-only venv (`--venv`, filled from the package registry; skipped with
the reason if it does not install). `--self-check` runs handarm and Pinocchio on a few targets of two robots
and fails unless handarm solves every one (ctest -L real_robots runs it; it asserts no times).
tools/bench.sh runs the full comparison; tools/bench_report.py puts it in bench/RESULTS.md.
"""
import argparse
import json
import math
import os
import statistics
import sys
import tempfile
import time
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np

import python_peers as peers

ROOT = Path(__file__).resolve().parent.parent
REAL_ROBOTS = ROOT / "tests" / "real_robots"
TOLERANCE = peers.TOLERANCE  # m and rad
# Two robots whose every tip the default call solves in the full run: an arm with continuous joints (Pinocchio's
# (cos, sin) coordinates) and an arm with a gripper of mimic joints.
SELF_CHECK_ROBOTS = ("kinova", "talos_left_arm")
SELF_CHECK_TARGETS = 5


# ---- the workers: one library and one robot each, in its own interpreter ----

def timed_rounds(problems, solve, rounds):
    """The first round's answers (one call per problem, as a user makes it) and per problem the fastest round's
    time: on a shared machine a call now and then waits a time slice (about 4 ms) for a CPU, and TRAC-IK's call,
    which waits for both of its threads, more often than one of one thread."""
    answers, times = peers.timed_solves(problems, solve)
    for _ in range(rounds - 1):
        times = np.minimum(times, peers.timed_solves(problems, solve)[1])
    return answers, [float(t) for t in times]


def worker_handarm(robot):
    import handarm
    model = handarm.Model.from_urdf(robot["urdf"], package_paths=[robot["share"]])
    out = {"library": "handarm", "version": "this tree",
           "ik_call": "solver.solve(T), solver = handarm.IkSolver(robot, tip): the default settings (dls, restarts "
                      "within 20 ms) prepared per tip, as TRAC-IK's solver is, from q = 0",
           "fk_jacobian_call": "robot.fk_jacobian(q, frame, None, out) (frame = robot.frame_index(tip))",
           "tips": {}}
    for tip in robot["tips"]:
        qs, goals = np.asarray(tip["qs"]), np.asarray(tip["goals"])
        frame = model.frame_index(tip["tip"])
        arrays = (np.empty((4, 4)), np.empty((6, model.nq), order="F"))
        solver = handarm.IkSolver(model, tip["tip"])
        answers, times = timed_rounds(goals, lambda goal: peers.converged_q(solver.solve(goal)), robot["rounds"])
        # The same solves through the one-call form, handarm.ik(robot, tip, T), for the table beside.
        _, ik_times = timed_rounds(goals, lambda goal: peers.robot_ik(handarm, model, tip["tip"], goal),
                                   robot["rounds"])
        out["tips"][tip["tip"]] = {
            "frame_error": peers.frame_error(goals, qs, lambda q: model.fk(q, frame)),
            "fk_jacobian_us": peers.timed_per_call(list(qs), lambda q: model.fk_jacobian(q, frame, None, arrays)),
            "answers": answers, "times_us": times, "ik_times_us": ik_times}
    return out


def worker_pinocchio(robot):
    import pinocchio as pin
    model = pin.buildModelFromUrdf(robot["urdf"], mimic=True)  # as pin_worker.py: mimic joints from their leaders
    data = model.createData()
    coordinates = {model.names[j]: (model.joints[j].idx_q, model.joints[j].nq) for j in range(1, model.njoints)
                   if model.joints[j].nq > 0}

    def pin_q(values):  # handarm's q (joint-name order) as Pinocchio's: a continuous joint is (cos, sin)
        q = pin.neutral(model)
        for name, value in zip(robot["joints"], values):
            index, nq = coordinates[name]
            q[index:index + nq] = [value] if nq == 1 else [math.cos(value), math.sin(value)]
        return q

    def named_q(q):  # Pinocchio's q as handarm's
        return [float(q[i]) if nq == 1 else math.atan2(q[i + 1], q[i])
                for i, nq in (coordinates[name] for name in robot["joints"])]

    out = {"library": "Pinocchio", "version": pin.__version__, "ik_call": peers.CLIK_CALL,
           "fk_jacobian_call": peers.PIN_FK_JACOBIAN_CALL, "tips": {}}
    for tip in robot["tips"]:
        qs, goals = [pin_q(q) for q in tip["qs"]], np.asarray(tip["goals"])
        frame = model.getBodyId(tip["tip"])

        def pose(q):
            pin.framesForwardKinematics(model, data, q)
            return data.oMf[frame].homogeneous

        # One round: the CLIK loop takes 10-100 ms a target.
        answers, times = peers.timed_solves(goals, lambda goal: peers.pinocchio_clik(pin, model, data, frame, goal))
        out["tips"][tip["tip"]] = {
            "frame_error": peers.frame_error(goals, qs, pose),
            "fk_jacobian_us": peers.timed_per_call(qs, peers.pinocchio_fk_jacobian(pin, model, data, frame)),
            "answers": [None if q is None else named_q(q) for q in answers], "times_us": times}
    return out


def worker_tracik(robot):
    import pytracik
    out = {"library": "TRAC-IK (pytracik)", "version": "0.0.3", "ik_call": peers.TRACIK_CALL, "tips": {},
           "skipped": {}}
    index = {name: i for i, name in enumerate(robot["joints"])}
    for tip in robot["tips"]:
        chain = tip["chain"]  # per coordinate of TRAC-IK's chain (see tracik_chain)
        solver = peers.tracik_solver(robot["urdf"], robot["root"], tip["tip"])
        if solver.dof != len(chain):
            out["skipped"][tip["tip"]] = f"its chain has {solver.dof} joints, the URDF's path {len(chain)}"
            continue
        lower, upper = solver.joint_limits
        for i, coordinate in enumerate(chain):
            if coordinate["limits"]:
                lower[i], upper[i] = coordinate["limits"]
        solver.joint_limits = (lower, upper)

        def chain_q(values):
            return [values[index[c["leader"]]] * c["multiplier"] + c["offset"] for c in chain]

        def named_q(coordinates):  # TRAC-IK's answer as handarm's q; a leader's own coordinate first
            values = [0.0] * len(robot["joints"])
            chosen = set()
            for own in (True, False):
                for value, c in zip(coordinates, chain):
                    if (c["joint"] == c["leader"]) == own and c["leader"] not in chosen:
                        values[index[c["leader"]]] = (value - c["offset"]) / c["multiplier"]
                        chosen.add(c["leader"])
            return values

        goals = np.asarray(tip["goals"])
        answers, times = timed_rounds(peers.tracik_problems(goals),
                                      peers.tracik_solve(pytracik, solver, np.zeros(len(chain))), robot["rounds"])
        out["tips"][tip["tip"]] = {
            "frame_error": peers.frame_error(goals, [chain_q(q) for q in tip["qs"]],
                                             lambda q: peers.tracik_pose(solver, q)),
            "answers": [None if q is None else named_q(q) for q in answers], "times_us": times}
    return out


WORKERS = {"handarm": worker_handarm, "pinocchio": worker_pinocchio, "tracik": worker_tracik}


# ---- the parent: robots, targets, workers, the check ----

def tracik_chain(urdf, path):
    """Per moving joint of `path` (root first), TRAC-IK's chain coordinate: the joint, the independent joint it
    follows (itself unless a mimic) with value = multiplier * leader's + offset, and its URDF <limit> (lower,
    upper), or None for a continuous joint or one without (TRAC-IK's own then)."""
    joints = {joint.get("name"): joint for joint in ET.parse(urdf).getroot().findall("joint")}
    chain = []
    for name, kind in path:
        if kind == "fixed":
            continue
        leader, multiplier, offset = name, 1.0, 0.0
        while joints[leader].find("mimic") is not None:  # a mimic of a mimic: its leader's leader
            mimic = joints[leader].find("mimic")
            leader = mimic.get("joint")
            offset += multiplier * float(mimic.get("offset", 0.0))
            multiplier *= float(mimic.get("multiplier", 1.0))
        limit = joints[name].find("limit")
        bounded = kind != "continuous" and limit is not None
        chain.append({"joint": name, "leader": leader, "multiplier": multiplier, "offset": offset,
                      "limits": [float(limit.get("lower", 0.0)), float(limit.get("upper", 0.0))] if bounded else None})
    return chain


def robot_data(robot, share, pinocchio, count, rounds):
    """What every worker gets for one robot: its URDF, joints, and per tip its chain, configurations and targets."""
    root = next(link for link in robot.links if link not in robot.joints)
    tips = []
    for tip in robot.tips():
        qs = robot.random_qs(count, tip)  # the tests' IK stream: the first `count` of their targets
        reply = pinocchio.ask(urdf=str(robot.urdf), joints=robot.model.joint_names, configs=[q.tolist() for q in qs],
                              links=[tip])
        tips.append({"tip": tip, "qs": [q.tolist() for q in qs],
                     "goals": [np.asarray(pose[0]).reshape(4, 4).tolist() for pose in reply["poses"]],
                     "chain": tracik_chain(robot.urdf, robot.path(tip)), "moving": robot.independent_joints(tip)})
    return {"id": robot.id, "urdf": str(robot.urdf), "share": str(share), "root": root,
            "joints": list(robot.model.joint_names), "rounds": rounds, "tips": tips}


def verdicts(real, robot, pinocchio, tip, answers):
    """Per answer: "none" (the library gave none), "solved" (Pinocchio's FK of it within the tolerance of the
    target and the tip's joints within their limits), "off" (off the target) or, only out of the limits, by how
    much (m or rad)."""
    given = [q for q in answers if q is not None]
    poses = iter(pinocchio.ask(urdf=str(robot.urdf), joints=robot.model.joint_names, configs=given,
                               links=[tip["tip"]])["poses"] if given else [])
    moving = tip["moving"]
    out = []
    for goal, q in zip(tip["goals"], answers):
        if q is None:
            out.append("none")
            continue
        position_error, angle = real.pose_errors(np.asarray(next(poses)[0]).reshape(4, 4), np.asarray(goal))
        q = np.asarray(q)[moving]
        overshoot = max(0.0, float(np.max(robot.lower[moving] - q)), float(np.max(q - robot.upper[moving])))
        out.append("off" if position_error > TOLERANCE or angle > TOLERANCE else overshoot or "solved")
    return out


def checked_rows(real, robot, pinocchio, data, results, skipped):
    """One row per tip: each library's share solved (the check) and its times."""
    rows = []
    for tip in data["tips"]:
        row = {"robot": robot.id, "tip": tip["tip"], "joints": len(tip["chain"]), "independent": len(tip["moving"]),
               "targets": len(tip["goals"])}
        for library, by_tip in results.items():
            measured = by_tip.get(tip["tip"])
            if measured is None:
                continue
            if measured["frame_error"] > 1e-9:
                skipped[f"{library} {robot.id} {tip['tip']}"] = \
                    f"its FK differs from Pinocchio's by {measured['frame_error']:.3g}"
                continue
            row[library] = summary(verdicts(real, robot, pinocchio, tip, measured["answers"]), measured["times_us"])
            if "fk_jacobian_us" in measured:
                row[library]["fk_jacobian_us"] = measured["fk_jacobian_us"]
            if "ik_times_us" in measured:
                row[library]["ik_median_us"] = statistics.median(measured["ik_times_us"])
        rows.append(row)
    return rows


def summary(checked, times):
    """The share solved, the answers the check rejected (the library's own success, not the check's: off the
    target, or only out of the limits and by how much at most) and the times."""
    solved = checked.count("solved")
    overshoots = [v for v in checked if isinstance(v, float)]
    return {"solved": solved, "count": len(checked), "solved_pct": 100.0 * solved / len(checked),
            "rejected_off": checked.count("off"), "rejected_limits": len(overshoots),
            "max_overshoot": max(overshoots, default=0.0),
            "median_us": statistics.median(times), "p95_us": peers.percentile(times, 0.95), "max_us": max(times)}


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--targets", type=int, default=300, help="IK targets per tip")
    parser.add_argument("--rounds", type=int, default=3,
                        help="rounds of every tip's targets for handarm and TRAC-IK: times are each target's fastest")
    parser.add_argument("--robots", help="comma-separated ids of robots.txt; default: all")
    parser.add_argument("--peers", default="tracik,pinocchio", help="comma-separated; empty: handarm alone")
    parser.add_argument("--venv", default=str(ROOT / "build" / "bench" / "venv"),
                        help="python_peers.py's bench-only virtual environment, for TRAC-IK (made if needed)")
    parser.add_argument("--python-dir", default=str(ROOT / "build" / "python"), help="where `import handarm` is")
    parser.add_argument("--out", help="write the results as JSON here")
    parser.add_argument("--self-check", action="store_true",
                        help=f"handarm and Pinocchio on {SELF_CHECK_TARGETS} targets per tip of "
                             f"{' and '.join(SELF_CHECK_ROBOTS)}; exit 1 unless handarm solves every one")
    parser.add_argument("--worker", choices=sorted(WORKERS), help=argparse.SUPPRESS)
    parser.add_argument("--data", help=argparse.SUPPRESS)
    parser.add_argument("--worker-out", help=argparse.SUPPRESS)
    args = parser.parse_args()

    if args.worker:
        result = WORKERS[args.worker](json.loads(Path(args.data).read_text()))
        Path(args.worker_out).write_text(json.dumps(result))
        return 0

    # The tests' robots, tips and configurations; their module imports handarm (and pytest).
    sys.path[:0] = [args.python_dir, str(REAL_ROBOTS)]
    import test_example_robot_data as real
    found = sorted(real.VENV.glob("lib/python3*/site-packages/cmeel.prefix/share/example-robot-data/package.xml"))
    if not found:
        print(f"real_robots: {real.VENV} holds no example-robot-data; tools/setup.sh makes it", file=sys.stderr)
        return 1
    share = found[0].parent.parent
    ids = (list(SELF_CHECK_ROBOTS) if args.self_check else
           args.robots.split(",") if args.robots else sorted(real.ROBOTS))
    count, rounds = (SELF_CHECK_TARGETS, 1) if args.self_check else (args.targets, args.rounds)
    libraries = ["handarm", *(["pinocchio"] if args.self_check else [p for p in args.peers.split(",") if p])]
    handarm_env = dict(os.environ, PYTHONPATH=os.pathsep.join(filter(None, [args.python_dir,
                                                                            os.environ.get("PYTHONPATH")])))
    venv_env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}  # as the tests' Pinocchio worker
    pythons = {"handarm": ("/usr/bin/python3", None), "pinocchio": (str(real.VENV / "bin" / "python"), None)}
    if "tracik" in libraries:
        pythons["tracik"] = peers.venv_python(args.venv, "tracik")

    load = os.getloadavg()
    started = time.strftime("%Y-%m-%d %H:%M UTC", time.gmtime())
    pinocchio = real.Pinocchio()
    rows, about, skipped = [], {}, {}
    try:
        with tempfile.TemporaryDirectory() as folder:
            for robot_id in ids:
                robot = real.Robot(robot_id, share, Path(folder))
                data = robot_data(robot, share, pinocchio, count, rounds)
                data_path = Path(folder) / f"{robot_id}.json"
                data_path.write_text(json.dumps(data))
                results = {}
                for library in libraries:
                    python, why = pythons[library]
                    if python:
                        print(f"real_robots: {robot_id}: {library}", file=sys.stderr, flush=True)
                        command = [python, str(Path(__file__).resolve()), "--worker", library, "--data", str(data_path)]
                        result, why = peers.run_worker(command, handarm_env if library == "handarm" else venv_env)
                    if why:
                        skipped[f"{library} {robot_id}"] = why
                        print(f"real_robots: {library} on {robot_id} skipped: {why}", file=sys.stderr)
                        continue
                    for tip, reason in result.pop("skipped", {}).items():
                        skipped[f"{library} {robot_id} {tip}"] = reason
                    results[library] = result.pop("tips")
                    about[library] = result
                rows += checked_rows(real, robot, pinocchio, data, results, skipped)
    finally:
        pinocchio.close()

    for row in rows:
        cells = [f"{row['robot']:18s} {row['tip']:30s} {row['joints']:2d} joints"]
        for library in libraries:
            r = row.get(library)
            if r:
                cells.append(f"{library} {r['solved_pct']:6.2f} % median {r['median_us']:8.1f} p95 "
                             f"{r['p95_us']:8.1f} us" + (f" FK+J {r['fk_jacobian_us']:.2f} us" if "fk_jacobian_us" in r
                                                        else ""))
        print("; ".join(cells))
    for what, why in skipped.items():
        print(f"{what}: skipped ({why})")
    if args.out:
        report = {"targets": count, "rounds": rounds, "date": started, "load_avg": load,
                  "end_load_avg": os.getloadavg(), "tolerance": TOLERANCE,
                  "libraries": about, "rows": rows, "skipped": skipped}
        Path(args.out).write_text(json.dumps(report, indent=1) + "\n")
    if args.self_check:
        unsolved = [f"{row['robot']} {row['tip']}: {row['handarm']['solved']}/{count}" if "handarm" in row else
                    f"{row['robot']} {row['tip']}: not measured" for row in rows
                    if row.get("handarm", {}).get("solved") != count]
        ran = all("pinocchio" in row for row in rows)
        ok = rows and not unsolved and ran
        print("real_robots self-check: " + ("ok" if ok else f"FAILED: {unsolved or 'Pinocchio did not run'}"))
        return 0 if ok else 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
