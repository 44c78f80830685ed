"""The module as a whole: its version, how its objects show themselves, the examples of docs/python.md, and
`import handarm` in a Python that cannot run it."""
import os
import re
import shutil
import subprocess
import sys

import numpy as np
import pytest

import handarm

KIN = os.environ["HANDARM_KIN"]
CONFIGS = os.environ["HANDARM_CONFIGS"]
SOURCE = os.path.abspath(os.path.join(CONFIGS, ".."))
PUMA = os.path.join(CONFIGS, "robots", "puma560.urdf")


def test_the_version_is_the_projects_as_the_tools_say_it():
    said = subprocess.run([KIN, "--version"], capture_output=True, text=True, check=True).stdout
    assert re.fullmatch(r"handarm-kin (\S+)( \(git [^)]+\))?\n", said).group(1) == handarm.__version__
    assert re.fullmatch(r"\d+\.\d+\.\d+", handarm.__version__)


def test_a_model_shows_its_name_joints_and_frames():
    robot = handarm.Model.from_urdf(PUMA)
    assert repr(robot) == "Model(name='puma560', nq=6, frames=8)"
    assert len(robot.frame_names) == 8


def test_an_ik_result_shows_its_errors_in_full_precision():
    robot = handarm.Model.from_urdf(PUMA)
    q = np.array([0.3, -0.4, 0.2, 0.5, -0.6, 0.7])
    result = handarm.ik(robot, "link6", robot.fk(q, "link6"), q0=q + 0.05)
    assert result.status == "converged" and 0 < result.position_error < 1e-6 and 0 < result.orientation_error
    assert repr(result) == (f"IkResult(status='converged', iterations={result.iterations}, restarts=0, "
                            f"position_error={result.position_error!r}, "
                            f"orientation_error={result.orientation_error!r})")


def test_a_run_shows_its_id_exit_ticks_and_tables(tmp_path):
    run = handarm.run(os.path.join(CONFIGS, "planar_line.yaml"), overrides={"run.duration": 0.1},
                      output=str(tmp_path / "r"), run_id="shown", quiet=True)
    assert repr(run) == (f"Run({str(tmp_path / 'r')!r}, run_id='shown', exit='completed', ticks=21, tables=["
                         "'command', 'figure', 'force', 'gains', 'ik_status', 'run_control', 'setpoint', 'state'])")


def python_blocks(path):
    with open(path) as file:
        return re.findall(r"^```python\n(.*?)^```$", file.read(), re.S | re.M)


def test_the_ik_batch_example_of_docs_python_md_runs_as_written(monkeypatch, capsys):
    blocks = [block for block in python_blocks(os.path.join(SOURCE, "docs", "python.md")) if "ik_batch(" in block]
    assert len(blocks) == 1
    monkeypatch.chdir(SOURCE)  # its paths are the source tree's, as the README's
    exec(compile(blocks[0], "docs/python.md", "exec"), {})
    assert re.fullmatch(r"100 targets, \d+ converged\n", capsys.readouterr().out)


def test_docs_python_md_names_every_name_the_module_exports():
    with open(os.path.join(SOURCE, "docs", "python.md")) as file:
        text = file.read()
    for name in handarm.__all__:
        assert re.search(rf"\b{name}\b", text), name


def import_error(python, *prelude):
    """What `import handarm` raises in the interpreter `python` (after the statements of prelude), its last line."""
    code = "; ".join([*prelude, "import handarm"])
    done = subprocess.run([python, "-c", code], capture_output=True, text=True, timeout=60)
    assert done.returncode == 1, done.stdout + done.stderr
    return done.stderr.strip().splitlines()[-1]


def says_which_python_to_use(message):
    # The module of build/python was built for the Python these tests run in (ctest: /usr/bin/python3).
    assert message.startswith("ImportError: ") and "numpy" in message
    assert f"built for {sys.executable} (Python {sys.version.split()[0]})" in message
    assert f"PYTHONPATH={os.path.dirname(os.path.dirname(handarm.__file__))} {sys.executable}" in message


def test_import_without_numpy_says_which_python_the_module_was_built_for():
    says_which_python_to_use(import_error(sys.executable, "import sys", "sys.modules['numpy'] = None"))


def other_python3():
    """The python3 first on the PATH when it is another Python than this one and has no numpy (a pyenv shim)."""
    found = shutil.which("python3")
    if not found or os.path.realpath(found) == os.path.realpath(sys.executable):
        return None
    done = subprocess.run([found, "-c", "import numpy"], capture_output=True, timeout=60)
    return found if done.returncode != 0 else None


@pytest.mark.skipif(other_python3() is None, reason="python3 on the PATH is this Python, or has numpy")
def test_import_in_the_python3_first_on_the_path_without_numpy_says_which_python_to_use():
    other = other_python3()
    message = import_error(other)
    says_which_python_to_use(message)
    itself = subprocess.run([other, "-c", "import sys; print(sys.executable, sys.version.split()[0])"],
                            capture_output=True, text=True, timeout=60).stdout.split()
    assert f"this Python, {itself[0]} (Python {itself[1]})" in message
