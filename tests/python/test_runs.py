"""handarm.read_run on a real run folder (handarm-run --inproc: no network), against the run's own files."""
import json
import os
import subprocess

import numpy as np
import pytest

import handarm

RUN = os.environ["HANDARM_RUN"]
CONFIGS = os.environ["HANDARM_CONFIGS"]


@pytest.fixture(scope="module")
def planar_run(tmp_path_factory):
    folder = str(tmp_path_factory.mktemp("runs") / "planar")
    done = subprocess.run([RUN, os.path.join(CONFIGS, "planar_line.yaml"), "--inproc", "--set", "run.duration=1",
                           "--output", folder], capture_output=True, text=True)
    assert done.returncode == 0, done.stdout + done.stderr
    return folder


def test_read_run_gives_every_table_and_run_json(planar_run):
    run = handarm.read_run(planar_run)
    with open(os.path.join(planar_run, "run.json")) as file:
        assert run.record == json.load(file)
    ticks = run.summary["ticks_count"]
    assert ticks == 201
    for table in ("state", "command", "setpoint", "gains", "ik_status", "force", "figure"):
        assert table in run.tables
    assert len(run.state) == ticks and len(run.figure) == ticks
    np.testing.assert_array_equal(run.state.tick, np.arange(ticks))
    np.testing.assert_allclose(run.state.t_s, np.arange(ticks) * 0.005, rtol=0, atol=1e-12)
    assert [name for name in run.state.dtype.names if name.startswith("q_")] == [
        "q_joint1_rad", "q_joint2_rad", "q_joint3_rad", "q_joint4_rad"]
    assert run.state.run_id[0] == run.record["run_id"]
    assert run.figure.error_mm.max() == pytest.approx(run.summary["max_tracking_error_m"] * 1000, rel=1e-6)
    assert run.gains.behaviour_name.dtype.kind == "U" and run.gains.alpha1_ratio.dtype == np.float64


def test_a_folder_that_is_no_run_is_refused_naming_it(tmp_path):
    with pytest.raises(handarm.RunError, match=f"{tmp_path}: not a run folder \\(no run.json\\)"):
        handarm.read_run(str(tmp_path))
    with pytest.raises(handarm.RunError, match="not a folder"):
        handarm.read_run(str(tmp_path / "missing"))


def test_a_damaged_table_is_refused_naming_the_file_and_line(planar_run, tmp_path):
    broken = tmp_path / "state.csv"
    with open(os.path.join(planar_run, "state.csv")) as file:
        lines = file.read().splitlines()
    broken.write_text("\n".join(lines[:3] + [lines[3].rsplit(",", 1)[0]]) + "\n")
    with pytest.raises(handarm.RunError, match=f"{broken}:4: "):
        handarm.read_table(str(broken))
