"""Arguments that once hung a solve, were cast without a word, or raised errors that named nothing: ik's time
budget and restarts, integers beyond C++'s range, complex numbers, paths with a NUL byte; and Ctrl-C in a long
solve."""
import os
import re
import subprocess
import sys

import numpy as np
import pytest

import handarm

CONFIGS = os.environ["HANDARM_CONFIGS"]
PUMA = os.path.join(CONFIGS, "robots", "puma560.urdf")
PLANAR = os.path.join(CONFIGS, "planar_line.yaml")
INFINITE = float("inf")


@pytest.fixture(scope="module")
def puma():
    return handarm.Model.from_urdf(PUMA)


def test_ctrl_c_stops_a_solve_without_end_within_a_tenth_of_a_second():
    # A tolerance of 0 is never met: the solve restarts for as long as its restarts last (hours here). SIGINT comes
    # from a thread while the main thread solves; the child prints how long after it the KeyboardInterrupt came.
    code = f"""
import os, signal, threading, time
import handarm
robot = handarm.Model.from_urdf({PUMA!r})
sent = []
def interrupt():
    sent.append(time.monotonic())
    os.kill(os.getpid(), signal.SIGINT)
threading.Timer(0.5, interrupt).start()
try:
    handarm.ik(robot, "link6", [0.4, 0.1, 0.3], position_tolerance=0.0, time_budget_us=float("inf"),
               restarts=10**9)
except KeyboardInterrupt:
    print(time.monotonic() - sent[0])
"""
    try:
        done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=30)
    except subprocess.TimeoutExpired:
        pytest.fail("the solve went on 30 s after SIGINT")
    assert done.returncode == 0, done.stderr
    assert float(done.stdout) < 0.1


def test_an_infinite_budget_with_unlimited_restarts_is_refused_naming_both(puma):
    with pytest.raises(ValueError, match=r"time_budget_us is inf and restarts unlimited \(2147483647, the default\)"):
        handarm.ik(puma, "link6", [0.4, 0.1, 0.3], time_budget_us=INFINITE)
    with pytest.raises(ValueError, match="time_budget_us is inf and restarts unlimited"):
        handarm.ik_batch(puma, "link6", np.zeros((1, 3)), options=handarm.SolveOptions(time_budget_us=INFINITE))
    assert handarm.ik(puma, "link6", [0.4, 0.1, 0.3], time_budget_us=INFINITE, restarts=5).status == "converged"


@pytest.mark.parametrize("name, value, range_", [
    ("restarts", 10**12, "0 to 2147483647"),
    ("restarts", 2**63, "0 to 2147483647"),
    ("max_iterations", 10**12, "1 to 2147483647"),
    ("max_backtracks", -2**40, "0 to 2147483647"),
    ("stall_iterations", 2**31, "0 to 2147483647"),
    ("seed", -1, "0 to 18446744073709551615"),
    ("seed", 2**64, "0 to 18446744073709551615"),
])
def test_an_integer_option_out_of_range_names_the_option_and_its_range(puma, name, value, range_):
    message = re.escape(f"{name} is {value}; it must be an integer from {range_}")
    with pytest.raises(ValueError, match=message):
        handarm.ik(puma, "link6", [0.4, 0.1, 0.3], **{name: value})
    with pytest.raises(ValueError, match=message):
        handarm.SolveOptions(**{name: value})
    options = handarm.SolveOptions()
    with pytest.raises(ValueError, match=message):
        setattr(options, name, value)


def test_an_integer_option_that_is_no_integer_is_refused_naming_it(puma):
    with pytest.raises(TypeError, match="restarts: expected an integer, got float"):
        handarm.ik(puma, "link6", [0.4, 0.1, 0.3], restarts=1.5)
    with pytest.raises(TypeError, match="max_iterations: expected an integer or None, got str"):
        handarm.SolveOptions(max_iterations="5")
    assert handarm.SolveOptions(restarts=np.int64(3), max_iterations=None).restarts == 3


def test_complex_numbers_are_refused_not_cast(puma):
    target = puma.fk(np.full(6, 0.2), "link6")
    for q0 in (np.zeros(6) + 0.1j, [0.1j] * 6):
        with pytest.raises(TypeError, match="q0: complex numbers; expected real numbers"):
            handarm.ik(puma, "link6", target, q0=q0)
    with pytest.raises(TypeError, match="target: complex numbers; expected real numbers"):
        handarm.ik(puma, "link6", target[:3, 3] + 0j)


@pytest.mark.parametrize("call, name", [
    (lambda: handarm.Model.from_urdf(PUMA + "\0.yaml"), "path"),
    (lambda: handarm.Model.from_urdf(PUMA, package_paths=["pack\0ages"]), "package_paths[0]"),
    (lambda: handarm.check(PLANAR + "\0x"), "config"),
    (lambda: handarm.run(PLANAR + "\0x"), "config"),
    (lambda: handarm.run(PLANAR, output="/tmp/out\0put"), "output"),
    (lambda: handarm.HandArmController(PLANAR + "\0x"), "config"),
    (lambda: handarm.HandArmController.from_config(PLANAR + "\0x"), "config"),
])
def test_a_path_with_a_nul_byte_is_refused_shown_whole(call, name):
    with pytest.raises(ValueError) as raised:
        call()
    message = str(raised.value)
    assert re.fullmatch(rf"{re.escape(name)}: '.*\\x00.*': the path contains a NUL byte", message), message
