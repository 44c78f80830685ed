"""The Python bindings give the C++ library's numbers (through handarm-kin, the CLI on the same library) and
its errors as exceptions. Run by ctest: HANDARM_KIN, HANDARM_CONFIGS and PYTHONPATH=build/python are set."""
import json
import os
import subprocess
import threading

import numpy as np
import pytest

import handarm

KIN = os.environ["HANDARM_KIN"]
ROBOTS = os.path.join(os.environ["HANDARM_CONFIGS"], "robots")
PUMA = os.path.join(ROBOTS, "puma560.urdf")
HAND = os.path.join(ROBOTS, "puma560_salisbury.yaml")


def kin(*args):
    out = subprocess.run([KIN, *args], capture_output=True, text=True)
    return json.loads(out.stdout), out.returncode


def csv(values):
    return ",".join(repr(float(v)) for v in values)


@pytest.fixture(scope="module")
def puma():
    return handarm.Model.from_urdf(PUMA)


def random_configurations(robot, n, seed=7):
    rng = np.random.default_rng(seed)
    return rng.uniform(robot.lower, robot.upper, size=(n, robot.nq))


def test_the_model_names_its_joints_frames_and_groups():
    hand = handarm.Model.from_urdf(HAND)
    assert hand.nq == 15
    assert hand.joint_names[:6] == ["joint1", "joint2", "joint3", "joint4", "joint5", "joint6"]
    assert "arm" in hand.groups and hand.groups["arm"] == [0, 1, 2, 3, 4, 5]
    assert len(hand.frame_names) > hand.nq
    assert np.all(hand.lower <= hand.upper)


@pytest.mark.parametrize("robot_file,frame", [("puma560.urdf", "link6"), ("puma560_salisbury.yaml", "f1_tip")])
def test_fk_and_jacobian_equal_the_cli_to_1e_15(robot_file, frame):
    robot = handarm.Model.from_urdf(os.path.join(ROBOTS, robot_file))
    for q in random_configurations(robot, 5):
        pose, code = kin("fk", "--urdf", os.path.join(ROBOTS, robot_file), "--frame", frame, "--q", csv(q))
        assert code == 0
        T = robot.fk(q, frame)
        np.testing.assert_allclose(T[:3, 3], pose["position"], rtol=0, atol=1e-15)
        np.testing.assert_allclose(T[:3, :3], pose["rotation"], rtol=0, atol=1e-15)
        np.testing.assert_array_equal(T[3], [0, 0, 0, 1])
        jac, code = kin("jacobian", "--urdf", os.path.join(ROBOTS, robot_file), "--frame", frame, "--q", csv(q))
        np.testing.assert_allclose(robot.jacobian(q, frame), jac["jacobian"], rtol=0, atol=1e-15)


@pytest.mark.parametrize("robot_file,frame", [("puma560.urdf", "link6"), ("puma560_salisbury.yaml", "f1_tip")])
def test_fk_jacobian_in_one_call_equals_the_cli_to_1e_15_by_name_index_and_into_out(robot_file, frame):
    robot = handarm.Model.from_urdf(os.path.join(ROBOTS, robot_file))
    index = robot.frame_index(frame)
    assert robot.frame_names[index] == frame
    out_c = (np.empty((4, 4)), np.empty((6, robot.nq)))
    out_f = (np.empty((4, 4), order="F"), np.empty((6, robot.nq), order="F"))
    for q in random_configurations(robot, 3, seed=11):
        pose, _ = kin("fk", "--urdf", os.path.join(ROBOTS, robot_file), "--frame", frame, "--q", csv(q))
        jac, _ = kin("jacobian", "--urdf", os.path.join(ROBOTS, robot_file), "--frame", frame, "--q", csv(q))
        for T, J in (robot.fk_jacobian(q, frame), robot.fk_jacobian(q, index), robot.fk_jacobian(q, index, out=out_c),
                     robot.fk_jacobian(q, frame, None, out_f), robot.fk_jacobian(out=out_c, frame=index, q=list(q))):
            np.testing.assert_allclose(T[:3, 3], pose["position"], rtol=0, atol=1e-15)
            np.testing.assert_allclose(T[:3, :3], pose["rotation"], rtol=0, atol=1e-15)
            np.testing.assert_array_equal(T[3], [0, 0, 0, 1])
            np.testing.assert_allclose(J, jac["jacobian"], rtol=0, atol=1e-15)
            np.testing.assert_array_equal(T, robot.fk(q, frame))
            np.testing.assert_array_equal(J, robot.jacobian(q, frame))
        point = np.array([0.01, -0.02, 0.03])
        np.testing.assert_array_equal(robot.fk_jacobian(q, index, point)[1], robot.jacobian(q, frame, point))
        np.testing.assert_array_equal(robot.fk(q, index, out=out_c[0]), robot.fk(q, frame))
        np.testing.assert_array_equal(robot.jacobian(q, index, point, out=out_f[1]), robot.jacobian(q, frame, point))


def test_fk_jacobian_writes_into_out_and_returns_it(puma):
    out = (np.zeros((4, 4)), np.zeros((6, 6)))
    returned = puma.fk_jacobian(np.full(6, 0.3), "link6", out=out)
    assert returned is out
    assert returned[0] is out[0] and returned[1] is out[1]
    assert out[0][3, 3] == 1.0 and np.any(out[1] != 0)
    T = np.zeros((4, 4))
    assert puma.fk(np.zeros(6), "link6", out=T) is T


def test_fk_jacobian_refuses_bad_input_with_the_documented_exception(puma):
    q = np.zeros(6)
    good = (np.empty((4, 4)), np.empty((6, 6)))
    with pytest.raises(handarm.ModelError, match="unknown frame 'nope'"):
        puma.fk_jacobian(q, "nope")
    with pytest.raises(handarm.ModelError, match="unknown frame 'nope'"):
        puma.frame_index("nope")
    with pytest.raises(handarm.ModelError, match=r"frame index 99 is out of range \(\d+ frames: 0 to \d+\)"):
        puma.fk_jacobian(q, 99)
    with pytest.raises(handarm.ModelError, match="frame index -1 is out of range"):
        puma.fk(q, -1)
    with pytest.raises(TypeError, match=r"frame: expected a frame name \(str\) or index \(int, from Model.frame_index\), "
                                        "got float"):
        puma.fk_jacobian(q, 6.0)
    with pytest.raises(TypeError, match="frame: expected a frame name"):
        puma.jacobian(q, True)
    with pytest.raises(handarm.ModelError, match="q has 2 values but model 'puma560' has 6 moving joints"):
        puma.fk_jacobian([1.0, 2.0], "link6")
    with pytest.raises(handarm.ModelError, match=r"q\[2\] \(joint 'joint3'\) is nan, not a finite number"):
        puma.fk_jacobian([0, 0, np.nan, 0, 0, 0], "link6", out=good)
    with pytest.raises(ValueError, match="q: expected a vector of joint values, got an array of 2 dimensions"):
        puma.fk_jacobian(np.zeros((6, 1)), "link6")
    with pytest.raises(TypeError, match=r"out: expected a tuple \(T, J\)"):
        puma.fk_jacobian(q, "link6", out=[good[0], good[1]])
    with pytest.raises(TypeError, match=r"out: expected a tuple \(T, J\)"):
        puma.fk_jacobian(q, "link6", out=(good[0],))
    expected_t = r"out \(T\): expected a writeable, C- or Fortran-contiguous float64 array of shape \(4, 4\), got "
    expected_j = r"out \(J\): expected a writeable, C- or Fortran-contiguous float64 array of shape \(6, 6\), got "
    with pytest.raises(TypeError, match=expected_t + "dtype float32"):
        puma.fk_jacobian(q, "link6", out=(np.empty((4, 4), np.float32), good[1]))
    with pytest.raises(TypeError, match=expected_j + "a list"):
        puma.fk_jacobian(q, "link6", out=(good[0], [[0.0] * 6] * 6))
    with pytest.raises(ValueError, match=expected_j + r"shape \(6, 5\)"):
        puma.fk_jacobian(q, "link6", out=(good[0], np.empty((6, 5))))
    with pytest.raises(ValueError, match=expected_t + r"shape \(16,\)"):
        puma.fk(q, "link6", out=np.empty(16))
    with pytest.raises(ValueError, match=expected_j + "a non-contiguous array"):
        puma.fk_jacobian(q, "link6", out=(good[0], np.empty((6, 12))[:, ::2]))
    read_only = np.empty((4, 4))
    read_only.flags.writeable = False
    with pytest.raises(ValueError, match=expected_t + "a read-only array"):
        puma.fk_jacobian(q, "link6", out=(read_only, good[1]))
    with pytest.raises(TypeError, match="point: expected 3 numbers"):
        puma.fk_jacobian(q, "link6", [0.0, 1.0])
    with pytest.raises(TypeError, match="fk_jacobian\\(\\) got an unexpected keyword argument 'outs'"):
        puma.fk_jacobian(q, "link6", outs=good)
    with pytest.raises(TypeError, match="fk_jacobian\\(\\) got multiple values for argument 'frame'"):
        puma.fk_jacobian(q, "link6", frame="link6")
    with pytest.raises(TypeError, match="fk_jacobian\\(\\) missing required argument 'frame'"):
        puma.fk_jacobian(q)
    with pytest.raises(TypeError, match="fk_jacobian\\(\\) takes at most 4 arguments \\(5 given\\)"):
        puma.fk_jacobian(q, "link6", None, good, 1)
    with pytest.raises(TypeError, match="needs an argument|requires a 'handarm._handarm.Model' object"):
        handarm.Model.fk_jacobian()
    unaligned = np.frombuffer(bytearray(16 * 8 + 1), dtype=np.float64, offset=1, count=16).reshape(4, 4)
    with pytest.raises(ValueError, match=expected_t + "an unaligned array"):
        puma.fk(q, "link6", out=unaligned)


@pytest.mark.parametrize("solver", handarm.solvers())
def test_ik_gives_the_clis_result_for_the_same_seed(puma, solver):
    q_goal = np.array([0.1, 0.2, -0.3, 0.4, 0.5, 0.6])
    goal = puma.fk(q_goal, "link6")[:3, 3]
    seed = np.array([0.0, 0.3, -0.5, 0.2, 0.4, 0.3])
    cli, _ = kin("ik", "--urdf", PUMA, "--frame", "link6", "--target", csv(goal), "--seed", csv(seed),
                 "--solver", solver, "--max-iter", "300", "--restarts", "100", "--time-budget-us", "inf")
    res = handarm.ik(puma, "link6", goal, solver=solver, q0=seed, max_iterations=300, restarts=100,
                     time_budget_us=INFINITE)
    assert res.status == cli["status"]
    assert res.iterations == cli["iterations"]
    np.testing.assert_array_equal(res.q, cli["q"])


def test_a_pose_target_is_solved_and_checked_by_fk(puma):
    q_goal = np.array([0.3, -0.4, 0.2, 0.5, -0.6, 0.7])
    T = puma.fk(q_goal, "link6")
    res = handarm.ik(puma, "link6", T, q0=q_goal + 0.05)
    assert res.status == "converged"
    reached = puma.fk(res.q, "link6")
    assert np.linalg.norm(reached[:3, 3] - T[:3, 3]) <= 1e-6
    assert np.linalg.norm(reached[:3, :3] - T[:3, :3]) <= 1e-5


def test_the_batch_equals_one_call_per_target(puma):
    qs = random_configurations(puma, 20, seed=3)
    targets = np.stack([puma.fk(q, "link6") for q in qs])
    seeds = np.clip(qs + 0.1, puma.lower, puma.upper)
    batch = handarm.ik_batch(puma, "link6", targets, seeds, restarts=20, seed=5)
    for i in range(len(qs)):
        one = handarm.ik(puma, "link6", targets[i], q0=seeds[i], restarts=20, seed=5)
        assert batch["status"][i] == one.status
        np.testing.assert_array_equal(batch["q"][i], one.q)
    assert batch["q"].shape == (20, 6)


def expect_each_thread_its_answers(worker, answers, expected):
    """worker(k) run in one thread per list of answers; each thread's answers are the expected ones."""
    threads = [threading.Thread(target=worker, args=(k,)) for k in range(len(answers))]
    for thread in threads:
        thread.start()
    for thread in threads:
        thread.join()
    for mine in answers:
        for got, want in zip(mine, expected):
            assert got.status == want.status and got.iterations == want.iterations
            np.testing.assert_array_equal(got.q, want.q)


def test_calls_on_one_model_from_two_threads_give_each_call_its_own_answer():
    # ik() reuses a model's last task and solver for the next call that asks for the same ones; a call made while
    # another thread's solve has them builds its own. Each answer must be the one a fresh model gives.
    robot = handarm.Model.from_urdf(PUMA)
    qs = random_configurations(robot, 40, seed=11)
    calls = [(robot.fk(q, "link6"), dict(solver="dls" if i % 3 else "sdls")) if i % 2 else
             (robot.fk(q, "link6")[:3, 3], dict(solver="dls")) for i, q in enumerate(qs)]
    options = dict(time_budget_us=float("inf"), restarts=100, max_iterations=200)

    def solve(model, call):
        target, kind = call
        return handarm.ik(model, "link6", target, **kind, **options)

    expected = [solve(handarm.Model.from_urdf(PUMA), call) for call in calls]
    answers = [[None] * len(calls) for _ in range(2)]

    def worker(k):
        for _ in range(10):  # long enough for the two threads' solves to overlap (each lets go of the GIL)
            for i in (range(len(calls)) if k == 0 else reversed(range(len(calls)))):
                answers[k][i] = solve(robot, calls[i])

    expect_each_thread_its_answers(worker, answers, expected)


def test_bad_input_raises_the_documented_exception_with_the_clis_message(puma):
    q = np.zeros(6)
    with pytest.raises(handarm.ModelError, match="unknown frame 'nope'"):
        puma.fk(q, "nope")
    with pytest.raises(handarm.ModelError, match="q has 2 values but model 'puma560' has 6 moving joints"):
        puma.fk([1.0, 2.0], "link6")
    with pytest.raises(handarm.ModelError, match=r"q\[0\] \(joint 'joint1'\) is nan, not a finite number"):
        puma.jacobian([np.nan] * 6, "link6")
    with pytest.raises(ValueError, match="unknown solver 'x'"):
        handarm.ik(puma, "link6", [0.5, 0, 1], solver="x")
    with pytest.raises(ValueError, match=r"target: expected a 4 x 4 pose or a position of 3, got shape \(2, 1\)"):
        handarm.ik(puma, "link6", [0.5, 0.0])
    with pytest.raises(ValueError, match="target: not finite"):
        handarm.ik(puma, "link6", [0.5, np.inf, 1])
    with pytest.raises(ValueError, match="not a homogeneous transform"):
        handarm.ik(puma, "link6", np.ones((4, 4)))
    with pytest.raises(TypeError, match="ik: unknown option 'bogus'"):
        handarm.ik(puma, "link6", [0.5, 0, 1], bogus=1)
    with pytest.raises(ValueError, match="max_step is -1.0*; it must be a positive number"):
        handarm.ik(puma, "link6", [0.5, 0, 1], max_step=-1)
    with pytest.raises(ValueError, match=r"seeds: expected shape \(2, 6\), got \(1, 6\)"):
        handarm.ik_batch(puma, "link6", np.zeros((2, 3)), np.zeros((1, 6)))
    with pytest.raises(handarm.ConfigError):
        handarm.Model.from_urdf(os.path.join(ROBOTS, "no_such_robot.yaml"))


def test_an_unreachable_target_is_answered_unreachable(puma):
    res = handarm.ik(puma, "link6", [5.0, 0.0, 0.0])
    assert res.status == "unreachable"
    assert res.message


# ---- the task and the solver options as Python classes (SolveOptions, SolverSettings, PositionTask, PoseTask) ----

GOAL_Q = np.array([0.3, -0.4, 0.2, 0.5, -0.6, 0.7])
INFINITE = float("inf")


def test_the_options_classes_have_the_cpp_names_and_defaults_and_a_readable_repr():
    o = handarm.SolveOptions()
    assert (o.position_tolerance, o.orientation_tolerance, o.max_iterations, o.respect_position_limits) == \
        (1e-6, 1e-6, None, True)
    assert (o.max_backtracks, o.stuck_step, o.escape_perturbation, o.max_escapes) == (0, 1e-12, 0.1, 3)
    assert (o.stall_decrease, o.stall_iterations, o.restarts, o.time_budget_us, o.seed) == \
        (0.1, None, 2**31 - 1, 20000.0, 1)
    assert repr(handarm.SolveOptions(max_iterations=5, restarts=0)).startswith(
        "SolveOptions(position_tolerance=1e-06, orientation_tolerance=1e-06, max_iterations=5, ")
    s = handarm.SolverSettings()
    assert (s.max_step, s.max_joint_step, s.increment_evaluation, s.switch_distance, s.gain_directions) == \
        (None, np.pi / 4, "every_iteration", 0.005, 3)
    assert repr(handarm.SolverSettings(max_step=0.01)) == ("SolverSettings(max_step=0.01, max_joint_step="
                                                          "0.7853981633974483, increment_evaluation='every_iteration', "
                                                          "switch_distance=0.005, gain_directions=3)")


def test_solve_options_reach_the_solver_and_give_the_clis_result(puma):
    goal = puma.fk(GOAL_Q, "link6")[:3, 3]
    seed = np.full(6, 0.1)
    cli, _ = kin("ik", "--urdf", PUMA, "--frame", "link6", "--target", csv(goal), "--seed", csv(seed), "--solver",
                 "jt", "--tol", "1e-2", "--max-iter", "500", "--restarts", "0")
    options = handarm.SolveOptions(position_tolerance=1e-2, max_iterations=500, restarts=0)
    res = handarm.ik(puma, "link6", goal, solver="jt", q0=seed, options=options)
    assert (res.status, res.iterations) == (cli["status"], cli["iterations"]) == ("converged", 8)
    np.testing.assert_array_equal(res.q, cli["q"])
    # the tolerance: the default takes more steps; a keyword beside the options overrides their field
    assert handarm.ik(puma, "link6", goal, solver="jt", q0=seed, options=options, position_tolerance=1e-6).iterations > 8
    # max_iterations and restarts: one step per attempt, three restarts
    pose = puma.fk(GOAL_Q, "link6")
    res = handarm.ik(puma, "link6", pose, options=handarm.SolveOptions(max_iterations=1, restarts=3,
                                                                        time_budget_us=INFINITE))
    assert (res.status, res.iterations, res.restarts) == ("iteration_limit", 4, 3)
    # the time budget: spent before the first step
    res = handarm.ik(puma, "link6", pose, options=handarm.SolveOptions(max_iterations=1, time_budget_us=1e-3))
    assert (res.status, res.iterations, res.restarts) == ("iteration_limit", 0, 0)


def test_position_only_and_a_position_task_ignore_the_orientation(puma):
    target = puma.fk(GOAL_Q, "link6")
    target[:3, :3] = np.eye(3)
    pose = handarm.ik(puma, "link6", target)
    assert np.linalg.norm(puma.fk(pose.q, "link6")[:3, :3] - np.eye(3)) <= 1e-6
    for res in (handarm.ik(puma, "link6", target, position_only=True),
                handarm.ik(puma, handarm.PositionTask(puma, "link6"), target)):
        assert res.status == "converged" and res.orientation_error == 0.0
        reached = puma.fk(res.q, "link6")
        assert np.linalg.norm(reached[:3, 3] - target[:3, 3]) <= 1e-6
        assert np.linalg.norm(reached[:3, :3] - np.eye(3)) > 0.1  # the orientation was not solved for


def test_solver_settings_reach_the_solver_and_give_the_clis_result(puma):
    goal = puma.fk(GOAL_Q, "link6")[:3, 3]
    seed = np.full(6, 0.1)
    settings = handarm.SolverSettings(max_step=0.01, max_joint_step=0.1, increment_evaluation="once",
                                      switch_distance=0.02)
    cli, _ = kin("ik", "--urdf", PUMA, "--frame", "link6", "--target", csv(goal), "--seed", csv(seed), "--solver",
                 "switched", "--restarts", "0", "--max-step", "0.01", "--max-joint-step", "0.1",
                 "--increment-evaluation", "once", "--switch-distance", "0.02", "--time-budget-us", "inf")
    untimed = dict(restarts=0, time_budget_us=INFINITE)
    res = handarm.ik(puma, "link6", goal, solver="switched", q0=seed, settings=settings, **untimed)
    assert (res.status, res.iterations) == (cli["status"], cli["iterations"])
    np.testing.assert_array_equal(res.q, cli["q"])
    default = handarm.ik(puma, "link6", goal, solver="switched", q0=seed, **untimed)
    assert res.iterations != default.iterations
    # each setting alone changes the solve: max_step, switch_distance (also as ik's keywords), max_joint_step
    for one in (dict(settings=handarm.SolverSettings(max_step=0.01)), dict(max_step=0.01),
                dict(settings=handarm.SolverSettings(switch_distance=0.2)), dict(switch_distance=0.2),
                dict(max_joint_step=0.01)):
        changed = handarm.ik(puma, "link6", goal, solver="switched", q0=seed, **untimed, **one)
        assert changed.status == "converged" and not np.array_equal(changed.q, default.q), one
    batch = handarm.ik_batch(puma, "link6", goal[None, :], seed[None, :], solver="switched", settings=settings,
                             options=handarm.SolveOptions(**untimed))
    np.testing.assert_array_equal(batch["q"][0], res.q)


def test_the_matrix_gains_directions_reach_the_solver_and_give_the_clis_result(puma):
    pose = puma.fk(GOAL_Q, "link6")
    seed = GOAL_Q + 0.2
    untimed = dict(restarts=0, time_budget_us=INFINITE, max_iterations=20000)
    answers = {}
    for directions in (1, 2, 6):
        cli, _ = kin("ik", "--urdf", PUMA, "--frame", "link6", "--target", csv(pose[:3, 3]), "--seed", csv(seed),
                     "--solver", "jt-matrix", "--gain-directions", str(directions), "--restarts", "0",
                     "--time-budget-us", "inf", "--max-iter", "20000")
        res = handarm.ik(puma, "link6", pose[:3, 3], solver="jt-matrix", q0=seed, gain_directions=directions,
                         **untimed)
        assert (res.status, res.iterations) == (cli["status"], cli["iterations"]), directions
        np.testing.assert_array_equal(res.q, cli["q"])
        answers[directions] = res
    # one direction is eq. 11 (jt; its step in another order of the same sums), more take fewer iterations
    jt = handarm.ik(puma, "link6", pose[:3, 3], solver="jt", q0=seed, **untimed)
    np.testing.assert_allclose(answers[1].q, jt.q, atol=1e-5)
    assert abs(answers[1].iterations - jt.iterations) <= 0.02 * jt.iterations
    assert answers[1].iterations > answers[2].iterations > answers[6].iterations
    with pytest.raises(ValueError, match=r"^gain_directions is 0; it must be an integer from 1 to "):
        handarm.ik(puma, "link6", pose, solver="jt-matrix", gain_directions=0)
    refused = subprocess.run([KIN, "ik", "--urdf", PUMA, "--frame", "link6", "--target", csv(pose[:3, 3]),
                              "--solver", "jt-matrix", "--gain-directions", "0"], capture_output=True, text=True)
    assert refused.returncode == 2 and "--gain-directions is 0; it must be at least 1" in refused.stderr


def test_a_trace_holds_every_iterate_as_the_clis_trace(puma, tmp_path):
    goal = puma.fk(GOAL_Q, "link6")[:3, 3]
    seed = np.full(6, 0.1)
    res = handarm.ik(puma, "link6", goal, solver="jt", q0=seed, restarts=0, time_budget_us=INFINITE, trace=True)
    trace = res.trace
    assert list(trace["iteration"]) == list(range(res.iterations + 1))
    assert trace["q"].shape == (res.iterations + 1, 6) and trace["error"].shape == (res.iterations + 1, 3)
    np.testing.assert_array_equal(trace["q"][0], seed)
    np.testing.assert_array_equal(trace["q"][-1], res.q)
    assert trace["position_error"][-1] == res.position_error <= 1e-6
    np.testing.assert_array_equal(trace["position_error"], np.linalg.norm(trace["error"], axis=1))
    path = tmp_path / "trace.csv"
    kin("ik", "--urdf", PUMA, "--frame", "link6", "--target", csv(goal), "--seed", csv(seed), "--solver", "jt",
        "--restarts", "0", "--time-budget-us", "inf", "--trace", str(path))
    rows = np.loadtxt(path, delimiter=",", skiprows=1)
    np.testing.assert_array_equal(rows[:, 0], trace["iteration"])
    np.testing.assert_allclose(rows[:, 6:], trace["q"], rtol=0, atol=1e-15)
    np.testing.assert_allclose(rows[:, 4], trace["position_error"], rtol=0, atol=1e-15)
    assert handarm.ik(puma, "link6", goal).trace is None


def test_a_task_carries_its_frame_point_and_weights_into_the_solve(puma):
    pose = puma.fk(GOAL_Q, "link6")
    task = handarm.PoseTask(puma, puma.frame_index("link6"))
    assert (task.dimension, task.frame, list(task.point)) == (6, "link6", [0, 0, 0])
    assert repr(task) == "PoseTask(frame='link6', point=[0.0, 0.0, 0.0])"
    np.testing.assert_array_equal(task.weights, np.ones(6))
    seed = np.full(6, 0.2)
    untimed = dict(restarts=0, time_budget_us=INFINITE)
    plain = handarm.ik(puma, "link6", pose, solver="jt", q0=seed, **untimed)
    same = handarm.ik(puma, task, pose, solver="jt", q0=seed, **untimed)
    np.testing.assert_array_equal(same.q, plain.q)
    task.weights = [1, 1, 1, 0.1, 0.1, 0.1]
    weighted = handarm.ik(puma, task, pose, solver="jt", q0=seed, **untimed)
    assert weighted.status == "converged" and weighted.iterations != plain.iterations
    point = [0.0, 0.0, 0.05]
    offset = handarm.PositionTask(puma, "link6", point=point)
    np.testing.assert_array_equal(handarm.ik(puma, offset, pose[:3, 3]).q, handarm.ik(puma, "link6", pose[:3, 3],
                                                                                      point=point).q)


def test_bad_options_and_tasks_raise_clear_errors(puma):
    with pytest.raises(TypeError, match="SolveOptions: unknown option 'bogus'"):
        handarm.SolveOptions(bogus=1)
    with pytest.raises(ValueError, match="restarts is -1; it must be an integer from 0 to 2147483647"):
        handarm.ik(puma, "link6", [0.5, 0, 1], options=handarm.SolveOptions(restarts=-1))
    with pytest.raises(ValueError, match="max_iterations is 0; it must be an integer from 1 to 2147483647"):
        handarm.ik(puma, "link6", [0.5, 0, 1], max_iterations=0)
    with pytest.raises(ValueError, match=r"stall_decrease is 1.5.*; it must lie in \(0, 1\)"):
        handarm.ik(puma, "link6", [0.5, 0, 1], stall_decrease=1.5)
    with pytest.raises(ValueError, match="position_tolerance is nan; it must be a number >= 0"):
        handarm.ik(puma, "link6", [0.5, 0, 1], position_tolerance=np.nan)
    with pytest.raises(ValueError, match="time_budget_us is -1.0*; it must be a positive number"):
        handarm.ik_batch(puma, "link6", np.zeros((1, 3)), time_budget_us=-1)
    with pytest.raises(ValueError, match="switch_distance is 0.0*; it must be a positive number"):
        handarm.ik(puma, "link6", [0.5, 0, 1], settings=handarm.SolverSettings(switch_distance=0))
    with pytest.raises(ValueError, match="increment_evaluation"):
        handarm.ik(puma, "link6", [0.5, 0, 1], increment_evaluation="sometimes")
    with pytest.raises(TypeError):
        handarm.SolverSettings(0.01)  # keywords only
    with pytest.raises(ValueError, match="task weights K_E: expected 3 values, got 2"):
        handarm.PositionTask(puma, "link6", weights=[1, 1])
    with pytest.raises(handarm.ModelError, match="unknown frame 'nope'"):
        handarm.PoseTask(puma, "nope")
    pose_task = handarm.PoseTask(puma, "link6")
    pose = puma.fk(GOAL_Q, "link6")
    with pytest.raises(ValueError, match="task: made for another Model than `robot`"):
        handarm.ik(handarm.Model.from_urdf(PUMA), pose_task, pose)
    with pytest.raises(ValueError, match="position_only: the task is a PoseTask"):
        handarm.ik(puma, pose_task, pose, position_only=True)
    with pytest.raises(ValueError, match="target: a PoseTask needs a 4 x 4 pose"):
        handarm.ik(puma, pose_task, pose[:3, 3])
    with pytest.raises(ValueError, match=r"point: a task has its own point \(Task.point\)"):
        handarm.ik(puma, pose_task, pose, point=[0, 0, 0.1])


def test_ik_on_a_tree_solves_the_fingertips_chain_and_keeps_the_other_joints():
    hand = handarm.Model.from_urdf(os.path.join(ROBOTS, "puma560_salisbury.urdf"))
    chain = [i for i, name in enumerate(hand.joint_names) if not name.startswith(("f1_", "f2_"))]  # arm + thumb
    others = [i for i in range(hand.nq) if i not in chain]
    solved = 0
    for q, q0 in zip(random_configurations(hand, 20, seed=3), random_configurations(hand, 20, seed=4)):
        target = hand.fk(q, "thumb_tip")
        result = handarm.ik(hand, "thumb_tip", target, q0=q0,
                            options=handarm.SolveOptions(time_budget_us=float("inf"), restarts=1000))
        solved += result.status == "converged"
        np.testing.assert_array_equal(result.q[others], q0[others])
        if result.status == "converged":
            np.testing.assert_allclose(hand.fk(result.q, "thumb_tip")[:3, 3], target[:3, 3], atol=2e-6)
    assert solved == 20


# ---- IkSolver: ik() prepared once, one target per call ----

def test_a_prepared_solver_gives_ik_s_answers_bit_for_bit_on_an_arm_and_a_tree():
    hand = handarm.Model.from_urdf(os.path.join(ROBOTS, "puma560_salisbury.urdf"))
    puma = handarm.Model.from_urdf(PUMA)
    options = dict(time_budget_us=float("inf"), restarts=50, seed=7)
    for robot, frame, kind in ((puma, "link6", {}), (puma, "link6", dict(solver="sdls", max_step=0.05)),
                               (hand, "thumb_tip", {}), (hand, "thumb_tip", dict(position_only=True))):
        solver = handarm.IkSolver(robot, frame, **kind, **options)
        assert solver.pose == ("position_only" not in kind)
        for q, q0 in zip(random_configurations(robot, 15, seed=5), random_configurations(robot, 15, seed=6)):
            target = robot.fk(q, frame)
            want = handarm.ik(robot, frame, target, q0=q0, **kind, **options)
            got = solver.solve(target, q0)
            assert (got.status, got.iterations, got.restarts) == (want.status, want.iterations, want.restarts)
            np.testing.assert_array_equal(got.q, want.q)
            np.testing.assert_array_equal(solver.solve(target, q0=q0).q, want.q)


def test_a_prepared_solver_solves_what_it_was_made_for_and_says_so_otherwise():
    puma = handarm.Model.from_urdf(PUMA)
    T = puma.fk(GOAL_Q, "link6")
    with pytest.raises(ValueError, match=r"^target: this IkSolver solves 4 x 4 poses; for a position of 3 make it "
                                         r"with position_only=True$"):
        handarm.IkSolver(puma, "link6").solve(T[:3, 3])
    position = handarm.IkSolver(puma, "link6", position_only=True)
    for target in (T, T[:3, 3]):
        result = position.solve(target, GOAL_Q + 0.05)
        assert result.status == "converged"
        assert np.linalg.norm(puma.fk(result.q, "link6")[:3, 3] - T[:3, 3]) <= 1e-6
    assert not handarm.IkSolver(puma, handarm.PositionTask(puma, "link6")).pose
    assert repr(position) == "IkSolver(solver='dls', position targets)"
    solver = handarm.IkSolver(puma, "link6")
    with pytest.raises(TypeError, match=r"^solve\(\) missing required argument 'target'$"):
        solver.solve()
    with pytest.raises(TypeError, match=r"^solve\(\) got an unexpected keyword argument 'seed'$"):
        solver.solve(T, seed=GOAL_Q)
    with pytest.raises(TypeError, match=r"^solve\(\) got multiple values for argument 'target'$"):
        solver.solve(T, target=T)
    with pytest.raises(TypeError, match=r"^solve\(\) takes at most 2 arguments \(3 given\)$"):
        solver.solve(T, GOAL_Q, GOAL_Q)
    with pytest.raises(handarm.ModelError, match="q0"):
        solver.solve(T, GOAL_Q[:5])
    with pytest.raises(TypeError, match=r"^ik: unknown option 'tolerance'$"):
        handarm.IkSolver(puma, "link6", tolerance=1e-3)


def test_one_prepared_solver_shared_by_threads_gives_each_call_its_own_answer():
    # Its workspace serves one solve at a time: a call from another thread waits, without the GIL.
    puma = handarm.Model.from_urdf(PUMA)
    solver = handarm.IkSolver(puma, "link6", time_budget_us=float("inf"), restarts=100)
    targets = [puma.fk(q, "link6") for q in random_configurations(puma, 40, seed=12)]
    expected = [solver.solve(T) for T in targets]
    answers = [[None] * len(targets) for _ in range(3)]

    def worker(k):
        for _ in range(10):
            for i in (range(len(targets)) if k % 2 == 0 else reversed(range(len(targets)))):
                answers[k][i] = solver.solve(targets[i])

    expect_each_thread_its_answers(worker, answers, expected)


def test_an_ik_result_is_a_named_tuple_of_its_fields():
    puma = handarm.Model.from_urdf(PUMA)
    result = handarm.IkSolver(puma, "link6").solve(puma.fk(GOAL_Q, "link6"), GOAL_Q + 0.05)
    assert isinstance(result, handarm.IkResult) and isinstance(result, tuple)
    status, q, iterations, restarts, position_error, orientation_error, time_us, message, trace = result
    assert (status, iterations, restarts, message, trace) == ("converged", result.iterations, 0, "", None)
    assert q.dtype == np.float64 and q.shape == (6,) and q.flags.writeable
    assert position_error == result.position_error <= 1e-6 and time_us > 0
    with pytest.raises(AttributeError):
        result.status = "stuck"
