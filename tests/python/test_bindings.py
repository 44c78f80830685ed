"""The Python bindings give the C++ library's numbers (through handarm-kin, the CLI on the same library) and
its errors as exceptions. Run by ctest: HANDARM_KIN, HANDARM_CONFIGS and PYTHONPATH=build/python are set."""
import json
import os
import subprocess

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


@pytest.mark.parametrize("solver", handarm.solvers())
def test_ik_gives_the_clis_result_for_the_same_seed(puma, solver):
    q_goal = np.array([0.1, 0.2, -0.3, 0.4, 0.5, 0.6])
    goal = puma.fk(q_goal, "link6")[:3, 3]
    seed = np.array([0.0, 0.3, -0.5, 0.2, 0.4, 0.3])
    cli, _ = kin("ik", "--urdf", PUMA, "--frame", "link6", "--target", csv(goal), "--seed", csv(seed),
                 "--solver", solver, "--max-iter", "300")
    res = handarm.ik(puma, "link6", goal, solver=solver, q0=seed, max_iterations=300)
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
