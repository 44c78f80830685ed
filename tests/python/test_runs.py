"""handarm.read_run on a real run folder (handarm-run --inproc: no network), against the run's own files."""
import json
import os
import re
import shutil
import subprocess
import sys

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


def test_dir_of_a_run_lists_its_tables_for_tab_completion(planar_run):
    run = handarm.read_run(planar_run)
    assert {"state", "figure", "command", "gains", "folder", "record", "summary", "tables", "to_pandas"} <= \
        set(dir(run))


def test_to_pandas_without_pandas_says_it_needs_pandas(planar_run, monkeypatch):
    run = handarm.read_run(planar_run)
    monkeypatch.setitem(sys.modules, "pandas", None)  # as in a Python without pandas
    with pytest.raises(ImportError, match="Run.to_pandas needs pandas"):
        run.to_pandas("state")


def test_to_pandas_gives_a_table_as_a_data_frame(planar_run):
    pandas = pytest.importorskip("pandas")
    run = handarm.read_run(planar_run)
    frame = run.to_pandas("state")
    assert isinstance(frame, pandas.DataFrame) and list(frame.columns) == list(run.state.dtype.names)
    np.testing.assert_array_equal(frame["q_joint1_rad"].to_numpy(), run.state.q_joint1_rad)
    with pytest.raises(KeyError, match="no table 'nope'"):
        run.to_pandas("nope")


def read_run_in_a_child(folder, *prelude):
    """What read_run(folder) raises, as 'Type: message', read in a child Python with 20 s and 4 GiB of address
    space: a FIFO read as a file would block it, /dev/zero fill its memory."""
    code = "\n".join(["import resource, sys",
                      "resource.setrlimit(resource.RLIMIT_AS, (4 << 30, resource.RLIM_INFINITY))",
                      "import handarm", *prelude, "try:", "    handarm.read_run(sys.argv[1])",
                      "except Exception as error:", "    print(f'{type(error).__name__}: {error}')"])
    try:
        done = subprocess.run([sys.executable, "-c", code, folder], capture_output=True, text=True, timeout=20)
    except subprocess.TimeoutExpired:
        return "read_run did not return in 20 s"
    return done.stdout.strip() or done.stderr.strip()


@pytest.fixture
def damaged_run(planar_run, tmp_path):
    """A copy of the run folder with run.json and state.csv alone, to damage."""
    folder = tmp_path / "damaged"
    folder.mkdir()
    for name in ("run.json", "state.csv"):
        shutil.copyfile(os.path.join(planar_run, name), folder / name)
    assert handarm.read_run(str(folder)).state is not None
    return folder


@pytest.mark.parametrize("damage, why", [
    ("fifo", r"fifo.csv: not a regular file \(a FIFO\)"),
    ("device", r"zero.csv: not a regular file \(a character device\)"),
    ("directory", r"folder.csv: not a regular file \(a directory\)"),
    ("outside", r"outside.csv: a link to .*/outside.txt, outside the run folder"),
    ("binary", r"binary.csv: not text \(byte 0xff at offset 5 is not UTF-8\)"),
    ("nul", r"nul.csv:2: a NUL byte, not text"),
    ("json_fifo", r"run.json: not a regular file \(a FIFO\)"),
    ("json_binary", r"run.json: not text \(byte 0xfe at offset 1 is not UTF-8\)"),
])
def test_a_damaged_folder_is_refused_naming_the_file_and_why(damaged_run, tmp_path, damage, why):
    if damage == "fifo":
        os.mkfifo(damaged_run / "fifo.csv")
    elif damage == "device":
        os.symlink("/dev/zero", damaged_run / "zero.csv")
    elif damage == "directory":
        (damaged_run / "folder.csv").mkdir()
    elif damage == "outside":
        (tmp_path / "outside.txt").write_text("tick\n1\n")
        os.symlink(tmp_path / "outside.txt", damaged_run / "outside.csv")
    elif damage == "binary":
        (damaged_run / "binary.csv").write_bytes(b"tick\n\xff\xfe\n")
    elif damage == "nul":
        (damaged_run / "nul.csv").write_bytes(b"tick\n1\x00\n")
    elif damage == "json_fifo":
        os.remove(damaged_run / "run.json")
        os.mkfifo(damaged_run / "run.json")
    elif damage == "json_binary":
        (damaged_run / "run.json").write_bytes(b"{\xfe}")
    said = read_run_in_a_child(str(damaged_run))
    assert re.fullmatch(rf"RunError: {re.escape(str(damaged_run))}/{why}", said), said


def test_a_table_larger_than_the_cap_is_refused_unread(damaged_run):
    (damaged_run / "big.csv").write_text("tick\n" + "1\n" * 100)
    said = read_run_in_a_child(str(damaged_run), "handarm.runs.MAX_TABLE_BYTES = 100")
    assert said == f"RunError: {damaged_run}/big.csv: holds more than 100 bytes (handarm.runs.MAX_TABLE_BYTES)"


def test_a_link_to_a_table_inside_the_folder_is_read(damaged_run):
    os.symlink("state.csv", damaged_run / "again.csv")
    run = handarm.read_run(str(damaged_run))
    np.testing.assert_array_equal(run.again.tick, run.state.tick)


def test_a_path_with_a_nul_byte_is_refused_whole():
    with pytest.raises(handarm.RunError, match=re.escape(r"'run\x00s': the path contains a NUL byte")):
        handarm.read_run("run\0s")
    with pytest.raises(handarm.RunError, match=re.escape(r"'t\x00.csv': the path contains a NUL byte")):
        handarm.read_table("t\0.csv")
