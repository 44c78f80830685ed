#!/usr/bin/python3
"""handarm from Python beside the Python IK and kinematics libraries (issue 15's benchmark), in one run.

The same random in-limit Puma 560 targets (fixed seed) go to each library's fastest documented IK call from
Python; a solve counts only if an independent FK (standard DH, written out below) of the answer is within
1e-5 m and 1e-5 rad of the target and every joint is within the URDF's limits. Also FK + 6 x 6 Jacobian per
call from Python, and handarm.ik_batch against the C++ solves of `handarm-kin ik --batch` on the same targets.

Each library runs in a worker process of this script: handarm under Debian's /usr/bin/python3 (the module is
built against its pybind11 and numpy; PYTHONPATH=build/python), the peers (pin, roboticstoolbox-python,
pytracik, ikpy) in a bench-only virtual environment that `--venv DIR` creates and fills from the package
registry; a peer that does not install or import is skipped with the reason. `--self-check` runs handarm
alone on a few targets and fails unless every one is solved (ctest runs it so that this script never rots;
it asserts no times). tools/bench.sh runs the full comparison; tools/bench_report.py puts it in RESULTS.md.
"""
import argparse
import json
import math
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
URDF = ROOT / "configs" / "robots" / "puma560.urdf"
# The Puma 560's standard DH (d, a, alpha), as configs/robots/puma560.urdf and rtb.models.DH.Puma560(): DH frame 6
# is the URDF's link6 (the wrist centre); the URDF's flange is link6 Tz(FLANGE).
DH_D = (0.67183, 0.0, 0.15005, 0.4318, 0.0, 0.0)
DH_A = (0.0, 0.4318, 0.0203, 0.0, 0.0, 0.0)
DH_ALPHA = (math.pi / 2, 0.0, -math.pi / 2, math.pi / 2, -math.pi / 2, 0.0)
FLANGE = 0.05625
# The URDF's joint limits (rad): +-160, -45..225, -225..45, -110..170, +-100, +-266 degrees.
LOWER = np.radians([-160.0, -45.0, -225.0, -110.0, -100.0, -266.0])
UPPER = np.radians([160.0, 225.0, 45.0, 170.0, 100.0, 266.0])
TOLERANCE = 1e-5  # m and rad
SEED = 2000
PEERS = ("handarm", "pinocchio", "rtb", "tracik", "ikpy")
PIP_PACKAGES = {"pinocchio": "pin==4.1.0", "rtb": "roboticstoolbox-python==1.5.0", "tracik": "pytracik==0.0.3",
                "ikpy": "ikpy==4.2.1"}


def dh_fk(q):
    """The pose of DH frame 6 (link6) at q: the independent check of every library's answer."""
    t = np.eye(4)
    for theta, d, a, alpha in zip(q, DH_D, DH_A, DH_ALPHA):
        ct, st, ca, sa = math.cos(theta), math.sin(theta), math.cos(alpha), math.sin(alpha)
        t = t @ np.array([[ct, -st * ca, st * sa, a * ct], [st, ct * ca, -ct * sa, a * st], [0, sa, ca, d],
                          [0, 0, 0, 1]])
    return t


def rotation_angle(r):
    return math.acos(max(-1.0, min(1.0, (np.trace(r) - 1.0) / 2.0)))


def check(goal, q):
    """Solved: within the tolerance of the goal by the DH FK, and every joint within the limits."""
    if q is None or not np.all(np.isfinite(q)):
        return False
    q = np.asarray(q, dtype=float)
    if np.any(q < LOWER) or np.any(q > UPPER):
        return False
    reached = dh_fk(q)
    return (np.linalg.norm(reached[:3, 3] - goal[:3, 3]) <= TOLERANCE and
            rotation_angle(goal[:3, :3] @ reached[:3, :3].T) <= TOLERANCE)


def targets(count):
    """Random in-limit configurations (fixed seed) and the link6 poses they reach."""
    rng = np.random.default_rng(SEED)
    qs = LOWER + (UPPER - LOWER) * rng.random((count, 6))
    return qs, np.array([dh_fk(q) for q in qs])


def percentile(values, fraction):
    ordered = sorted(values)
    return ordered[min(len(ordered) - 1, int(len(ordered) * fraction))]


def quaternion(r):
    """(w, x, y, z) of a rotation matrix (Shepperd's method)."""
    trace = np.trace(r)
    if trace > 0:
        s = 2.0 * math.sqrt(trace + 1.0)
        return ((s / 4), (r[2, 1] - r[1, 2]) / s, (r[0, 2] - r[2, 0]) / s, (r[1, 0] - r[0, 1]) / s)
    i = int(np.argmax(np.diag(r)))
    j, k = (i + 1) % 3, (i + 2) % 3
    s = 2.0 * math.sqrt(1.0 + r[i, i] - r[j, j] - r[k, k])
    v = [0.0, 0.0, 0.0]
    v[i] = s / 4
    v[j] = (r[j, i] + r[i, j]) / s
    v[k] = (r[k, i] + r[i, k]) / s
    return ((r[k, j] - r[j, k]) / s, *v)


def timed_solves(problems, solve):
    """solve(problem) -> q or None, timed per call (wall clock)."""
    answers, times = [], []
    for problem in problems:
        begin = time.perf_counter_ns()
        q = solve(problem)
        times.append((time.perf_counter_ns() - begin) / 1e3)
        answers.append(None if q is None else [float(x) for x in q])
    return answers, times


def timed_per_call(configurations, call, rounds=15):
    """The fastest round's mean wall time (us) of call(q) over the configurations (on a shared machine the
    fastest round is the least disturbed one)."""
    per_round = []
    for _ in range(rounds):
        begin = time.perf_counter_ns()
        for q in configurations:
            call(q)
        per_round.append((time.perf_counter_ns() - begin) / 1e3 / len(configurations))
    return min(per_round)


def frame_error(goals, qs, fk):
    return max(float(np.max(np.abs(fk(q) - goal))) for goal, q in zip(goals[:20], qs[:20]))


# ---- the workers: one library each, in its own interpreter ----

def worker_handarm(qs, goals, args):
    import handarm
    robot = handarm.Model.from_urdf(str(URDF))
    out = {"library": "handarm", "version": "this tree",
           "frame_error": frame_error(goals, qs, lambda q: robot.fk(q, "link6"))}
    out["ik_call"] = "handarm.ik(robot, 'link6', T): the default call (dls, restarts within 20 ms), from q = 0"
    out["answers"], out["times_us"] = timed_solves(goals, lambda goal: robot_ik(handarm, robot, "link6", goal))
    # ik_batch against the C++ solves of `handarm-kin ik --batch` on the same targets, in alternating rounds. On a
    # loaded machine a solve now and then waits for a core for a time slice (4-16 ms), in either process; the
    # per-target fastest over the rounds leaves those out: batch = the binding's own time (wall less the solves,
    # fastest round) + the sum over targets of each one's fastest solve; C++ = the same sum of handarm-kin's.
    rounds, cpp = [], []
    for _ in range(args.batch_rounds):
        begin = time.perf_counter_ns()
        batch = handarm.ik_batch(robot, "link6", goals)
        rounds.append(((time.perf_counter_ns() - begin) / 1e3, np.asarray(batch["time_us"], dtype=float)))
        cpp.append(cpp_solve_times(goals, args.handarm_kin))
    solves = np.min([times for _, times in rounds], axis=0)
    out["batch_answers"] = [[float(x) for x in q] if s == "converged" else None
                            for q, s in zip(batch["q"], batch["status"])]
    out["batch_wall_us"] = min(wall for wall, _ in rounds)
    out["batch_us"] = min(wall - float(np.sum(times)) for wall, times in rounds) + float(np.sum(solves))
    out["cpp_batch_us"] = None if any(c is None for c in cpp) else float(np.sum(np.min(cpp, axis=0)))
    configurations = list(qs[:1000])
    # The fastest documented FK + Jacobian call: one call, the frame resolved once, into the caller's arrays (out
    # given by position: ~0.04 us less than by keyword). Also into new arrays, and the two calls fk and jacobian.
    frame = robot.frame_index("link6")
    arrays = (np.empty((4, 4)), np.empty((6, robot.nq), order="F"))
    out["fk_jacobian_call"] = "robot.fk_jacobian(q, frame, None, out) (frame = robot.frame_index('link6'), out = (T, J))"
    out["fk_jacobian_us"] = timed_per_call(configurations, lambda q: robot.fk_jacobian(q, frame, None, arrays))
    out["fk_jacobian_new_arrays_us"] = timed_per_call(configurations, lambda q: robot.fk_jacobian(q, "link6"))
    out["fk_and_jacobian_us"] = timed_per_call(configurations,
                                               lambda q: (robot.fk(q, "link6"), robot.jacobian(q, "link6")))
    return out


def converged_q(result):
    """A handarm solve's answer, only if it converged."""
    return result.q if result.status == "converged" else None


def robot_ik(handarm, robot, frame, goal):
    """The default call: what a user gets. The answer only if it converged."""
    return converged_q(handarm.ik(robot, frame, goal))


# Pinocchio has no IK function; its documentation's IK is this CLIK loop (examples/inverse-kinematics.py), here
# with eps = 1e-6 (its 1e-4 would fail the 1e-5 check). It does not respect joint limits.
CLIK_CALL = "the CLIK loop of Pinocchio's documentation (Python, eps 1e-6, DT 0.1, damp 1e-12), from q = 0"
CLIK_EPS, CLIK_IT_MAX, CLIK_DT, CLIK_DAMP = 1e-6, 1000, 1e-1, 1e-12
PIN_FK_JACOBIAN_CALL = "pin.computeFrameJacobian(model, data, q, frame, LOCAL_WORLD_ALIGNED) (fills data.oMf)"


def pinocchio_clik(pin, model, data, frame, goal):
    """Pinocchio's CLIK loop from q = neutral for the frame `frame` (an index) to the 4 x 4 goal: the q, or None.
    The loop drives the frame's joint to the goal less the frame's placement on it (the same pose of the frame)."""
    joint = model.frames[frame].parentJoint
    target = pin.SE3(goal[:3, :3].copy(), goal[:3, 3].copy()) * model.frames[frame].placement.inverse()
    q = pin.neutral(model)
    for _ in range(CLIK_IT_MAX):
        pin.forwardKinematics(model, data, q)
        i_m_d = data.oMi[joint].actInv(target)
        err = pin.log(i_m_d).vector
        if np.linalg.norm(err) < CLIK_EPS:
            return q
        jac = pin.computeJointJacobian(model, data, q, joint)
        jac = -pin.Jlog6(i_m_d.inverse()) @ jac
        v = -jac.T @ np.linalg.solve(jac @ jac.T + CLIK_DAMP * np.eye(6), err)
        q = pin.integrate(model, q, v * CLIK_DT)
    return None


def pinocchio_fk_jacobian(pin, model, data, frame):
    """Pinocchio's fastest FK + Jacobian of one frame from Python, as a call of q."""
    world = pin.LOCAL_WORLD_ALIGNED
    return lambda q: (pin.computeFrameJacobian(model, data, q, frame, world), data.oMf[frame])


def worker_pinocchio(qs, goals, args):
    import pinocchio as pin
    model = pin.buildModelFromUrdf(str(URDF))
    data = model.createData()
    frame = model.getFrameId("link6")

    def pose(q):
        pin.framesForwardKinematics(model, data, q)
        return data.oMf[frame].homogeneous

    out = {"library": "Pinocchio", "version": pin.__version__, "frame_error": frame_error(goals, qs, pose)}
    out["ik_call"] = CLIK_CALL
    out["answers"], out["times_us"] = timed_solves(goals, lambda goal: pinocchio_clik(pin, model, data, frame, goal))
    out["fk_jacobian_call"] = PIN_FK_JACOBIAN_CALL
    out["fk_jacobian_us"] = timed_per_call(list(qs[:1000]), pinocchio_fk_jacobian(pin, model, data, frame))
    return out


def worker_rtb(qs, goals, args):
    import roboticstoolbox as rtb
    robot = rtb.models.DH.Puma560()
    robot.qlim = np.array([LOWER, UPPER])  # the URDF's (they are RTB's too)
    ets = robot.ets()  # the C++ ETS: its fkine and jacob0 are ~10x the DH model's Python ones
    out = {"library": "Robotics Toolbox", "version": rtb.__version__,
           "frame_error": frame_error(goals, qs, lambda q: ets.fkine(q).A)}
    zero = np.zeros(6)

    def solve(goal):
        # tol bounds E = 1/2 e^T e: its default 1e-6 accepts |e| up to 1.4e-3; 1e-12 is |e| <= 1.4e-6.
        solution = ets.ik_LM(goal, q0=zero, tol=1e-12)
        return solution.q if solution.success else None

    out["ik_call"] = "ets.ik_LM(T, q0=0, tol=1e-12) (C++; 30 iterations, 100 searches, joint limits: its defaults)"
    out["answers"], out["times_us"] = timed_solves(goals, solve)
    out["fk_jacobian_call"] = "ets.fkine(q) and ets.jacob0(q)"
    out["fk_jacobian_us"] = timed_per_call(list(qs[:1000]), lambda q: (ets.fkine(q), ets.jacob0(q)), rounds=5)
    return out


TRACIK_CALL = "pytracik.ik(solver, seed 0, x, y, z, qx, qy, qz, qw): Speed, 5 ms, epsilon 1e-6"


def tracik_solver(urdf, base, tip):
    """TRAC-IK's 5 ms budget, Speed; epsilon 1e-6 as our tolerance (its 1e-5 per component can fail the check)."""
    from trac_ik import TracIK
    return TracIK(base_link_name=base, tip_link_name=tip, urdf_path=str(urdf), timeout=0.005, epsilon=1e-6,
                  solver_type="Speed")


def tracik_pose(solver, q):
    """TRAC-IK's FK of its chain's q, as a 4 x 4 pose."""
    position, rotation = solver.fk(np.asarray(q, dtype=float))
    return np.vstack([np.hstack([rotation, position[:, None]]), [0, 0, 0, 1]])


def tracik_problems(goals):
    """(goal, its quaternion) per goal: the binding's own call (TracIK.ik first finds the quaternion by an
    eigendecomposition, in Python) takes the quaternion, computed here before the timed loop."""
    return [(goal, quaternion(goal[:3, :3])) for goal in goals]


def tracik_solve(pytracik, solver, seed):
    """The call of one (goal, quaternion) problem from `seed`: the chain's q, or None."""
    def solve(problem):
        goal, (w, x, y, z) = problem
        result = pytracik.ik(solver._ik_solver, seed, goal[0, 3], goal[1, 3], goal[2, 3], x, y, z, w)
        return result[1:] if result[0] >= 0 else None
    return solve


def worker_tracik(qs, goals, args):
    import pytracik
    solver = tracik_solver(URDF, "base_link", "link6")
    out = {"library": "TRAC-IK (pytracik)", "version": "0.0.3",
           "frame_error": frame_error(goals, qs, lambda q: tracik_pose(solver, q))}
    out["ik_call"] = TRACIK_CALL
    out["answers"], out["times_us"] = timed_solves(tracik_problems(goals), tracik_solve(pytracik, solver, np.zeros(6)))
    return out


def worker_ikpy(qs, goals, args):
    import warnings
    import ikpy
    from ikpy.chain import Chain
    warnings.filterwarnings("ignore")
    chain = Chain.from_urdf_file(str(URDF), base_elements=["base_link"],
                                 active_links_mask=[False] + [True] * 6 + [False])
    flange = np.eye(4)
    flange[2, 3] = FLANGE
    inverse_flange = np.linalg.inv(flange)
    out = {"library": "ikpy", "version": ikpy.__version__,
           "frame_error": frame_error(goals, qs, lambda q: chain.forward_kinematics([0, *q, 0]) @ inverse_flange)}
    start = np.zeros(8)
    count = min(len(goals), args.ikpy_targets)

    def solve(goal):  # ikpy's chain ends at the flange: its target is link6's pose times Tz(flange)
        return chain.inverse_kinematics_frame(goal @ flange, initial_position=start, orientation_mode="all")[1:7]

    out["ik_call"] = f"chain.inverse_kinematics_frame(T Tz(flange), q = 0, orientation_mode='all'), first {count} targets"
    out["answers"], out["times_us"] = timed_solves(goals[:count], solve)
    return out


WORKERS = {"handarm": worker_handarm, "pinocchio": worker_pinocchio, "rtb": worker_rtb, "tracik": worker_tracik,
           "ikpy": worker_ikpy}


# ---- the parent: targets, workers, checks, the table ----

def venv_python(venv, peer):
    """The bench venv's interpreter with the peer installed, or (None, why)."""
    python = Path(venv) / "bin" / "python"
    if not python.exists():
        made = subprocess.run([sys.executable, "-m", "venv", str(venv)], capture_output=True, text=True)
        if made.returncode != 0:
            return None, "could not create the venv: " + made.stderr.strip()[-200:]
    installed = subprocess.run([str(python), "-m", "pip", "install", "-q", PIP_PACKAGES[peer]], capture_output=True,
                               text=True)
    if installed.returncode != 0:
        return None, f"pip install {PIP_PACKAGES[peer]} failed: " + installed.stderr.strip()[-300:]
    return str(python), None


def run_worker(command, env):
    """Runs `command` + ["--worker-out", FILE] (a worker of this script or of another bench script): (the JSON it
    wrote to FILE, None), or (None, why)."""
    with tempfile.NamedTemporaryFile(suffix=".json", delete=False) as out:
        out_path = out.name
    done = subprocess.run([*command, "--worker-out", out_path], capture_output=True, text=True, env=env)
    try:
        if done.returncode != 0:
            return None, f"exit {done.returncode}: " + (done.stderr.strip().splitlines() or ["?"])[-1][:300]
        return json.loads(Path(out_path).read_text()), None
    finally:
        os.unlink(out_path)


def cpp_solve_times(goals, handarm_kin):
    """The C++ solve times (time_us per target) of `handarm-kin ik --batch` on the same targets, or None."""
    if not handarm_kin or not Path(handarm_kin).exists():
        return None
    with tempfile.NamedTemporaryFile("w", suffix=".csv", delete=False) as csv:
        for goal in goals:
            csv.write(",".join(repr(float(x)) for x in (*goal[:3, 3], *quaternion(goal[:3, :3]))) + "\n")
    try:
        done = subprocess.run([handarm_kin, "ik", "--urdf", str(URDF), "--frame", "link6", "--batch", csv.name],
                              capture_output=True, text=True)
    finally:
        os.unlink(csv.name)
    rows = [json.loads(line) for line in done.stdout.splitlines() if line.strip()]
    return [row["time_us"] for row in rows] if len(rows) == len(goals) else None


def summarise(result, goals):
    answers = result["answers"]
    solved = sum(check(goal, q) for goal, q in zip(goals, answers))
    times = result["times_us"]
    return {"solved": int(solved), "count": len(answers), "solved_pct": 100.0 * solved / len(answers),
            "median_us": statistics.median(times), "p95_us": percentile(times, 0.95), "max_us": max(times)}


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--targets", type=int, default=2000)
    parser.add_argument("--venv", default=str(ROOT / "build" / "bench" / "venv"),
                        help="the bench-only virtual environment for the peers (created and filled if needed)")
    parser.add_argument("--peers", default=",".join(PEERS[1:]), help="comma-separated; empty: handarm alone")
    parser.add_argument("--python-dir", default=str(ROOT / "build" / "python"), help="where `import handarm` is")
    parser.add_argument("--handarm-kin", default=str(ROOT / "build" / "bin" / "handarm-kin"))
    parser.add_argument("--batch-rounds", type=int, default=3, help="ik_batch and handarm-kin ik --batch, alternating")
    parser.add_argument("--ikpy-targets", type=int, default=2000, help="ikpy takes ~10 ms a solve")
    parser.add_argument("--out", help="write the results as JSON here")
    parser.add_argument("--self-check", action="store_true",
                        help="handarm alone; exit 1 unless every target is solved (no timing asserted)")
    parser.add_argument("--worker", choices=sorted(WORKERS), help=argparse.SUPPRESS)
    parser.add_argument("--data", help=argparse.SUPPRESS)
    parser.add_argument("--worker-out", help=argparse.SUPPRESS)
    args = parser.parse_args()

    if args.worker:
        data = np.load(args.data)
        result = WORKERS[args.worker](data["qs"], data["goals"], args)
        Path(args.worker_out).write_text(json.dumps(result))
        return 0

    qs, goals = targets(args.targets)
    peers = [] if args.self_check else [p for p in args.peers.split(",") if p]
    env = dict(os.environ, PYTHONPATH=os.pathsep.join(filter(None, [args.python_dir, os.environ.get("PYTHONPATH")])))
    load = os.getloadavg()
    results, skipped = {}, {}
    with tempfile.TemporaryDirectory() as folder:
        data_path = os.path.join(folder, "targets.npz")
        np.savez(data_path, qs=qs, goals=goals)
        for peer in ["handarm", *peers]:
            python, why = ("/usr/bin/python3", None) if peer == "handarm" else venv_python(args.venv, peer)
            if python:
                print(f"python_peers: {peer}", file=sys.stderr, flush=True)
                command = [python, str(Path(__file__).resolve()), "--worker", peer, "--data", data_path,
                           "--ikpy-targets", str(args.ikpy_targets),
                           "--handarm-kin", args.handarm_kin if not args.self_check else "",
                           "--batch-rounds", str(1 if args.self_check else args.batch_rounds)]
                result, why = run_worker(command, env)
            if why:
                skipped[peer] = why
                print(f"python_peers: {peer} skipped: {why}", file=sys.stderr)
                continue
            if result["frame_error"] > 1e-9:
                skipped[peer] = f"its FK differs from the DH model's by {result['frame_error']:.3g}"
                continue
            result.update(summarise(result, goals))
            results[peer] = result
    if "handarm" not in results:
        print(f"python_peers: handarm failed: {skipped.get('handarm')}", file=sys.stderr)
        return 1
    ours = results["handarm"]
    ours["batch_solved"] = int(sum(check(goal, q) for goal, q in zip(goals, ours["batch_answers"])))
    cpp = ours["cpp_batch_us"]
    report = {"targets": args.targets, "seed": SEED, "load_avg": load, "date": time.strftime("%Y-%m-%d %H:%M UTC",
                                                                                            time.gmtime()),
              "results": {k: {x: y for x, y in v.items() if x not in ("answers", "times_us", "batch_answers")}
                          for k, v in results.items()},
              "skipped": skipped}
    for peer, r in results.items():
        print(f"{r['library']:24s} IK {r['solved_pct']:6.2f} % of {r['count']}, median {r['median_us']:9.1f} us, "
              f"p95 {r['p95_us']:9.1f} us" + (f"; FK + Jacobian {r['fk_jacobian_us']:.2f} us" if
                                               "fk_jacobian_us" in r else ""))
    print(f"handarm FK + Jacobian: fk_jacobian into new arrays {ours['fk_jacobian_new_arrays_us']:.2f} us, fk and "
          f"jacobian (two calls) {ours['fk_and_jacobian_us']:.2f} us")
    print(f"handarm ik_batch: {ours['batch_us'] / args.targets:.1f} us per target (fastest round's wall "
          f"{ours['batch_wall_us'] / args.targets:.1f}), {ours['batch_solved']} solved"
          + (f"; handarm-kin ik --batch's solves {cpp / args.targets:.1f} us per target" if cpp else ""))
    for peer, why in skipped.items():
        print(f"{peer}: skipped ({why})")
    if args.out:
        Path(args.out).write_text(json.dumps(report, indent=1) + "\n")
    if args.self_check:
        ok = ours["solved"] == args.targets and ours["batch_solved"] == args.targets
        print("python_peers self-check: " + ("ok" if ok else "FAILED: not every target solved"))
        return 0 if ok else 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
