"""handarm.HandArmController, handarm.run and handarm.check against handarm-run itself (--inproc, check)."""
import fcntl
import glob
import os
import subprocess
import sys
import threading

import numpy as np
import pytest

import handarm

RUN = os.environ["HANDARM_RUN"]
CONFIGS = os.environ["HANDARM_CONFIGS"]
BAD_CONFIGS = os.path.join(os.path.dirname(__file__), "..", "data", "bad_configs")
PLANAR = os.path.join(CONFIGS, "planar_line.yaml")
SHORT = {"run.duration": 1}


def cli(*arguments):
    return subprocess.run([RUN, *arguments], capture_output=True, text=True)


@pytest.fixture(scope="module")
def cli_run(tmp_path_factory):
    folder = str(tmp_path_factory.mktemp("cli") / "planar")
    done = cli(PLANAR, "--inproc", "--set", "run.duration=1", "--run-id", "same", "--output", folder)
    assert done.returncode == 0, done.stdout + done.stderr
    return folder


def test_run_writes_what_handarm_run_inproc_writes(cli_run, tmp_path):
    run = handarm.run(PLANAR, overrides=SHORT, output=str(tmp_path / "py"), run_id="same")
    assert isinstance(run, handarm.Run)
    for table in ("figure.csv", "state.csv", "command.csv", "gains.csv"):
        with open(os.path.join(cli_run, table), "rb") as a, open(tmp_path / "py" / table, "rb") as b:
            assert a.read() == b.read(), table
    assert run.summary["ticks_count"] == 201
    assert run.record["mode"] == "inproc" and run.record["exit"]["code"] == 0
    assert run.figure["error_mm"].max() < 1.0


def test_run_of_a_bad_config_raises_the_clis_message(tmp_path):
    bad = os.path.join(BAD_CONFIGS, "period_zero.yaml")
    with pytest.raises(handarm.ConfigError) as raised:
        handarm.run(bad, output=str(tmp_path / "o"))
    assert cli(bad, "--inproc", "--output", str(tmp_path / "o")).stderr == f"handarm-run: {raised.value}\n"
    assert not os.path.exists(tmp_path / "o")


def test_run_into_a_folder_another_run_holds_raises_the_clis_message(tmp_path):
    held = tmp_path / "held"
    held.mkdir()
    with open(held / ".lock", "w") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)
        with pytest.raises(handarm.InvalidArgument) as raised:
            handarm.run(PLANAR, overrides=SHORT, output=str(held))
        refused = cli(PLANAR, "--inproc", "--set", "run.duration=1", "--output", str(held))
    assert refused.returncode == 2
    assert refused.stderr == f"handarm-run: {raised.value}\n"
    assert "held" in str(raised.value)


def test_a_run_that_fails_raises_run_error_with_the_clis_message(tmp_path):
    # 10 us per tick in real time, not one step late allowed: no machine keeps up. (How it fails depends on the
    # timing; each run's reason is in its run.json, and both say it as handarm-run does.)
    impossible = {"controller.period": 1e-5, "plant.dt": 1e-5, "run.clock": "realtime", "run.duration": 0.05,
                  "run.max_missed_share": 0}
    with pytest.raises(handarm.RunError) as raised:
        handarm.run(PLANAR, overrides=impossible, output=str(tmp_path / "py"))
    assert (raised.value.exit_code, raised.value.folder) == (1, str(tmp_path / "py"))
    record = handarm.read_run(str(tmp_path / "py")).record
    assert record["exit"]["code"] == 1
    assert str(raised.value) == record["summary"]["failure"] != ""
    settings = [a for key, value in impossible.items() for a in ("--set", f"{key}={value}")]
    done = cli(PLANAR, "--inproc", *settings, "--output", str(tmp_path / "cli"))
    assert done.returncode == 1
    failure = handarm.read_run(str(tmp_path / "cli")).record["summary"]["failure"]
    assert f"handarm-run: {failure}\n" in done.stderr.split("\r")[-1]


def test_a_quiet_run_prints_nothing(tmp_path, capfd):
    handarm.run(PLANAR, overrides=SHORT, output=str(tmp_path / "loud"))
    loud = capfd.readouterr()
    assert "handarm-run: planar_line (200 ticks" in loud.out  # and on a terminal the progress line on stderr
    run = handarm.run(PLANAR, overrides=SHORT, output=str(tmp_path / "quiet"), quiet=True)
    assert capfd.readouterr() == ("", "")
    assert run.summary["ticks_count"] == 201
    with open(tmp_path / "quiet" / "summary.txt") as file:  # written all the same
        assert file.read() != ""


def test_a_quiet_run_that_fails_still_says_why_in_its_error(tmp_path, capfd):
    impossible = {"controller.period": 1e-5, "plant.dt": 1e-5, "run.clock": "realtime", "run.duration": 0.05,
                  "run.max_missed_share": 0}
    with pytest.raises(handarm.RunError) as raised:
        handarm.run(PLANAR, overrides=impossible, output=str(tmp_path / "q"), quiet=True)
    assert capfd.readouterr() == ("", "")
    assert str(raised.value) == handarm.read_run(str(tmp_path / "q")).record["summary"]["failure"] != ""


def test_overrides_as_a_list_like_set_and_their_errors_as_the_clis():
    assert handarm.check(PLANAR, overrides=["run.duration=1"]).endswith("200 ticks of 0.005 s)")
    with pytest.raises(handarm.ConfigError) as raised:
        handarm.check(PLANAR, overrides=["run.duration"])
    assert cli("check", PLANAR, "--set", "run.duration").stderr == f"handarm-run: {raised.value}\n"
    with pytest.raises(TypeError):
        handarm.check(PLANAR, overrides="run.duration=1")


def test_check_of_a_good_config_says_what_the_cli_says():
    assert handarm.check(PLANAR) + "\n" == cli("check", PLANAR).stdout


def test_check_gives_the_clis_exact_message_for_every_bad_config():
    configs = sorted(glob.glob(os.path.join(BAD_CONFIGS, "*.yaml")))
    assert len(configs) >= 30
    for config in configs:
        with pytest.raises(ValueError) as raised:
            handarm.check(config)
        assert isinstance(raised.value, (handarm.ConfigError, handarm.InvalidArgument)), config
        done = cli("check", config)
        assert done.returncode == 2, config
        assert done.stderr == f"handarm-run: {raised.value}\n", config


@pytest.mark.parametrize("name, key, line, message", [
    ("unknown_top_key", "colour", 26,
     "unknown key (expected name, robot, initial_q, task, trajectory, force, controller, plant, run)"),
    ("period_not_a_number", "controller.period", 14, "'fast' is not a number"),
    ("period_zero", "controller.period", 14, "0 is out of range [1e-05, 10]"),
    ("solver_unknown", "controller.solver", 14,
     "unknown solver 'newton' (solvers: jt, jt-fixed, jt-optimal, jt-matrix, pinv, dls, sdls, msdls, jt-msdls, switched)"),
])
def test_config_error_names_file_line_key_and_message(name, key, line, message):
    path = os.path.join(BAD_CONFIGS, name + ".yaml")
    with pytest.raises(handarm.ConfigError) as raised:
        handarm.check(path)
    error = raised.value
    assert (error.file, error.line, error.column, error.key, error.message) == (path, line, 1 if line == 26 else 11,
                                                                               key, message)
    assert str(error) == f"{path}:{line}:{error.column}: {key}: {message}"


def test_a_robot_description_error_is_a_config_error_with_its_file(tmp_path):
    robot = tmp_path / "robot.yaml"
    robot.write_text("urdf: missing.urdf\n")
    with pytest.raises(handarm.ConfigError) as raised:
        handarm.Model.from_urdf(str(robot))
    assert raised.value.file == str(robot)


def test_controller_steps_give_the_runs_commands_bit_for_bit(cli_run):
    run = handarm.read_run(cli_run)
    ctl = handarm.HandArmController.from_config(PLANAR, overrides=SHORT)
    assert ctl.behaviour == "hand_first_then_arm" and ctl.period == 0.005 and ctl.task_dimension == 3
    robot = handarm.Model.from_urdf(os.path.join(CONFIGS, "robots", "planar4.yaml"))
    joints = ctl.joint_names
    state, command, gains, status = run.state, run.command, run.gains, run.ik_status
    q = np.array([state[f"q_{j}_rad"][0] for j in joints])
    phases = set()
    for k in range(len(command)):
        qdot, step = ctl.step(k * ctl.period, q)
        q = np.clip(q + ctl.period * qdot, robot.lower, robot.upper)
        assert list(qdot) == [command[f"qd_{j}_rad_s"][k] for j in joints], k
        assert list(q) == [command[f"q_{j}_rad"][k] for j in joints], k
        assert step.alphas == (gains["alpha1_ratio"][k], gains["alpha2_ratio"][k], gains["alpha3_ratio"][k]), k
        assert step.phase == status["phase_name"][k], k
        phases.add(step.phase)
    assert phases == {"hand", "arm"}  # the schedule switched within the run


def test_controller_goal_and_reset():
    ctl = handarm.HandArmController(PLANAR)
    start, end = ctl.goal(0.0), ctl.goal(10.0)
    assert np.allclose(end[:3, 3] - start[:3, 3], [0, 0.3, 0])
    q = np.array(ctl.initial_q)
    first, _ = ctl.step(0.0, q)
    for k in range(1, 50):
        ctl.step(k * ctl.period, q)
    ctl.reset()
    again, _ = ctl.step(0.0, q)
    assert list(again) == list(first)


@pytest.mark.parametrize("q, message", [
    (np.zeros(3), "q"),
    (np.array([0, 0, np.nan, 0]), "q"),
])
def test_controller_refuses_a_bad_configuration(q, message):
    ctl = handarm.HandArmController(PLANAR)
    with pytest.raises(handarm.ModelError, match=message):
        ctl.step(0.0, q)
    with pytest.raises(ValueError, match="t: not finite"):
        ctl.step(float("nan"), np.zeros(4))


def test_controller_of_a_bad_config_raises_its_config_error():
    with pytest.raises(handarm.ConfigError) as raised:
        handarm.HandArmController.from_config(os.path.join(BAD_CONFIGS, "period_zero.yaml"))
    assert raised.value.key == "controller.period"


def progress_while(call):
    """How often this thread counted while call() ran in another thread: > 0 only if call() let go of the GIL.
    With a switch interval of 100 s the caller is never made to yield between its reads of the count and the
    call, and this thread counts only when it holds the GIL (between waits, which let go of it)."""
    counted = [0]
    during = []
    done = threading.Event()

    def caller():
        before = counted[0]
        call()
        during.append(counted[0] - before)
        done.set()

    interval = sys.getswitchinterval()
    sys.setswitchinterval(100)
    try:
        worker = threading.Thread(target=caller)
        worker.start()
        while not done.wait(0.0005):
            counted[0] += 1
        worker.join()
    finally:
        sys.setswitchinterval(interval)
    return during[0]


def test_a_run_releases_the_gil(tmp_path, monkeypatch):
    monkeypatch.setattr(handarm.runs, "read_run", lambda folder: folder)  # only the run itself is measured
    assert progress_while(lambda: handarm.run(PLANAR, output=str(tmp_path / "r"))) > 0


def test_a_batch_and_a_solve_release_the_gil():
    robot = handarm.Model.from_urdf(os.path.join(CONFIGS, "robots", "puma560.urdf"))
    rng = np.random.default_rng(1)
    qs = rng.uniform(robot.lower, robot.upper, size=(2000, robot.nq))
    targets = np.array([robot.fk(q, "link6") for q in qs])
    assert progress_while(lambda: handarm.ik_batch(robot, "link6", targets)) > 0
    # A tolerance of 0 is never met: 100,000 iterations (about 0.3 s) without a stop for stalls or restarts.
    endless = dict(position_tolerance=0.0, orientation_tolerance=0.0, max_iterations=100000, stall_iterations=0,
                   restarts=0, time_budget_us=float("inf"), stuck_step=0.0, max_escapes=0)
    result = []
    assert progress_while(lambda: result.append(handarm.ik(robot, "link6", targets[0], **endless))) > 0
    assert result[0].iterations == 100000


def test_batch_shapes_and_values_that_are_no_targets_raise_never_crash():
    robot = handarm.Model.from_urdf(os.path.join(CONFIGS, "robots", "puma560.urdf"))
    with pytest.raises(ValueError, match=r"targets: expected shape \(N, 4, 4\) or \(N, 3\)"):
        handarm.ik_batch(robot, "link6", np.zeros((2, 4, 3)))
    with pytest.raises(ValueError, match=r"targets\[1\]: not finite"):
        handarm.ik_batch(robot, "link6", np.array([[0.5, 0, 0.5], [np.nan, 0, 0]]))
    with pytest.raises(handarm.ModelError, match="unknown frame 'nope'"):
        handarm.ik_batch(robot, "nope", np.zeros((1, 3)))
    empty = handarm.ik_batch(robot, "link6", np.zeros((0, 3)))
    assert empty["q"].shape == (0, 6) and empty["status"] == []
    with pytest.raises(handarm.ModelError, match="unknown frame"):
        robot.fk(np.zeros(6), "")
    with pytest.raises(TypeError):
        robot.fk("not an array", "link6")
