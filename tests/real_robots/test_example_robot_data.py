"""The arms and hands of example-robot-data (robots.txt), as a user brings them: ctest -L real_robots.

For each robot:
- it loads as given, with handarm.Model.from_urdf(path, package_paths=[the package's share folder]): package://
  URIs resolved, every mesh found;
- FK of every link equals Pinocchio's (pin.buildModelFromUrdf(path, mimic=True): its mimic joints computed from
  their leaders, as handarm's) to 1e-12 m and 1e-12 rad at random configurations within the limits, the
  independent joints matched by name (handarm's q is in joint-name order, Pinocchio's in tree order);
- the default handarm.ik(robot, tip, target) call (dls, q0 = zeros; its 20 ms wall-clock budget replaced by a cap
  of 5000 restarts, so that what is solved does not depend on the machine's load) solves at least 99.5 % of
  reachable targets (FK of random q within the limits) of every tip: each leaf link of the URDF's
  tree below a moving joint, one per chain of moving joints (the one farthest down); a solve counts when it
  converged, the joints that move the tip are within their limits (the others keep q0's zeros, which may lie
  outside theirs) and Pinocchio's FK of its q is within the solver's 1e-6 m and 1e-6 rad of the target.

handarm runs here, under Debian's /usr/bin/python3 (PYTHONPATH=build/python); Pinocchio in pin_worker.py under
the venv's python that tools/setup.sh makes (tools/requirements-real-robots.txt: pin needs numpy 2, which
the module's pybind11 2.10 cannot share a process with). Environment: HANDARM_REAL_ROBOTS_VENV (default
build/venv), HANDARM_REAL_ROBOTS_TARGETS (IK targets per tip, default 1000). Fixed seeds (per robot); no timing
assertions: the FK errors, success rates and call times are printed (pytest -s).
The hardest tips, the gripper fingers of Panda and Baxter (a prismatic joint of 2 to 4 cm travel after 7 arm
joints), need the restarts: with 1000 they solved 97.5 % to 99.5 %, with 5000 99.8 % to 100 %.
"""
import json
import math
import os
import re
import statistics
import subprocess
import time
import xml.etree.ElementTree as ET
import zlib
from pathlib import Path

import numpy as np
import pytest

import handarm

HERE = Path(__file__).resolve().parent
VENV = Path(os.environ.get("HANDARM_REAL_ROBOTS_VENV", HERE.parents[1] / "build" / "venv"))
FK_CONFIGS = 50
IK_TARGETS = int(os.environ.get("HANDARM_REAL_ROBOTS_TARGETS", "1000"))
FK_TOLERANCE = 1e-12  # m and rad
IK_TOLERANCE = 1e-6 * 1.01  # the default position_tolerance and orientation_tolerance, and 1 % for the measure
IK_SHARE = 0.995
IK_OPTIONS = dict(time_budget_us=float("inf"), restarts=5000)


def read_robots():
    robots = {}
    for line in (HERE / "robots.txt").read_text().splitlines():
        if line.strip() and not line.startswith("#"):
            robot_id, path = line.split()
            robots[robot_id] = path
    return robots


ROBOTS = read_robots()

# URDFs that handarm refuses as given, with the reason, and the corrected copy the other checks use instead.
# alex_psyonic_hands.urdf: the mimic joints of both hands name their leaders without the side's prefix
# (<mimic joint="index_q1"/> in Left_index_q2 and in Right_index_q2; the joints are Left_index_q1 and
# Right_index_q1). Pinocchio's mimic model refuses it too; urdfdom does not look.
REFUSED_AS_GIVEN = {
    "alex_psyonic": "joint 'Left_index_q2' -> 'index_q1': no such joint",
}


def corrected_alex_psyonic(xml):
    root = ET.fromstring(xml)
    for joint in root.iter("joint"):
        mimic = joint.find("mimic")
        if mimic is not None:
            side = joint.get("name").split("_")[0]
            mimic.set("joint", f"{side}_{mimic.get('joint')}")
    return ET.tostring(root, encoding="unicode")


CORRECTIONS = {"alex_psyonic": corrected_alex_psyonic}


# ---- the venv, the package, Pinocchio ----

@pytest.fixture(scope="session")
def share():
    """The share folder of the venv's cmeel prefix, holding example-robot-data/package.xml."""
    python = VENV / "bin" / "python"
    assert python.exists(), f"{python}: no venv; tools/setup.sh makes it (tools/requirements-real-robots.txt)"
    found = sorted(VENV.glob("lib/python3*/site-packages/cmeel.prefix/share/example-robot-data/package.xml"))
    assert found, f"{VENV}: example-robot-data is not installed; run tools/setup.sh"
    return found[0].parent.parent


class Pinocchio:
    """pin_worker.py in the venv: one JSON line per request."""

    def __init__(self):
        env = {k: v for k, v in os.environ.items()
               if k not in ("PYTHONPATH", "LD_PRELOAD", "ASAN_OPTIONS", "UBSAN_OPTIONS", "LSAN_OPTIONS")}
        self.process = subprocess.Popen([str(VENV / "bin" / "python"), str(HERE / "pin_worker.py")], env=env,
                                        stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True)

    def ask(self, **request):
        self.process.stdin.write(json.dumps(request) + "\n")
        self.process.stdin.flush()
        line = self.process.stdout.readline()
        assert line, f"pin_worker.py ended (exit {self.process.poll()})"
        reply = json.loads(line)
        assert "error" not in reply, f"Pinocchio on {request.get('urdf')}: {reply.get('error')}"
        return reply

    def close(self):
        try:
            self.process.stdin.write(json.dumps({"quit": True}) + "\n")
            self.process.stdin.close()
        except BrokenPipeError:  # it ended already: ask() said so
            pass
        self.process.wait(timeout=30)


@pytest.fixture(scope="session")
def pinocchio(share):
    worker = Pinocchio()
    yield worker
    worker.close()


# ---- a robot: its URDF's tree, the model, random configurations ----

class Robot:
    def __init__(self, robot_id, share, tmp):
        self.id = robot_id
        self.given = share / "example-robot-data" / "robots" / ROBOTS[robot_id]
        self.urdf = self.given
        if robot_id in CORRECTIONS:
            self.urdf = tmp / f"{robot_id}.urdf"
            self.urdf.write_text(CORRECTIONS[robot_id](self.given.read_text()))
        self.model = handarm.Model.from_urdf(str(self.urdf), package_paths=[str(share)])
        root = ET.parse(self.urdf).getroot()
        self.joints = {}  # child link -> (joint name, type, parent link)
        for joint in root.findall("joint"):
            child, parent = joint.find("child").get("link"), joint.find("parent").get("link")
            self.joints[child] = (joint.get("name"), joint.get("type"), parent)
        self.mimics = {joint.get("name"): joint.find("mimic").get("joint") for joint in root.findall("joint")
                       if joint.find("mimic") is not None}  # follower -> leader
        self.links = [link.get("name") for link in root.findall("link")]
        self.lower, self.upper = np.asarray(self.model.lower), np.asarray(self.model.upper)

    def path(self, link):
        """The joints from the root to `link`: [(name, type)], root first."""
        out = []
        while link in self.joints:
            name, kind, link = self.joints[link]
            out.append((name, kind))
        return out[::-1]

    def independent_joints(self, tip):
        """The q indices of the joints that move `tip`: those on its path, a mimic joint's leader for it."""
        names = set()
        for name, kind in self.path(tip):
            if kind != "fixed":
                for _ in range(len(self.mimics) + 1):  # a mimic of a mimic: its leader's leader
                    name = self.mimics.get(name, name)
                names.add(name)
        return [self.model.joint_names.index(name) for name in sorted(names)]

    def tips(self):
        """The deepest link of each chain: of the leaves with the same moving joints, the one farthest down."""
        parents = {parent for _, _, parent in self.joints.values()}
        chains = {}
        for leaf in sorted(set(self.links) - parents):
            path = self.path(leaf)
            moving = tuple(name for name, kind in path if kind != "fixed")
            if moving and (moving not in chains or len(path) > len(self.path(chains[moving]))):
                chains[moving] = leaf
        return sorted(chains.values())

    def random_qs(self, count, stream):
        """`count` configurations within the limits (continuous joints in [-pi, pi]), the same ones for the
        same robot and stream whichever tests run."""
        rng = np.random.default_rng([zlib.crc32(self.id.encode()), zlib.crc32(stream.encode())])
        lower = np.where(np.isfinite(self.lower), self.lower, -math.pi)
        upper = np.where(np.isfinite(self.upper), self.upper, math.pi)
        return [rng.uniform(lower, upper) for _ in range(count)]


_robots = {}


@pytest.fixture
def robot(request, share, tmp_path_factory):
    robot_id = request.param
    if robot_id not in _robots:
        _robots[robot_id] = Robot(robot_id, share, tmp_path_factory.mktemp(robot_id))
    return _robots[robot_id]


def rotation_angle(a, b):
    """The angle between two rotation matrices, accurate near 0: ||A - B||_F = 2 sqrt(2) sin(angle / 2)."""
    return 2.0 * math.asin(min(1.0, np.linalg.norm(a - b) / (2.0 * math.sqrt(2.0))))


def pose_errors(ours, theirs):
    return np.linalg.norm(ours[:3, 3] - theirs[:3, 3]), rotation_angle(ours[:3, :3], theirs[:3, :3])


# ---- the checks ----

@pytest.mark.parametrize("robot_id", sorted(ROBOTS))
def test_loads_as_given(robot_id, share):
    path = share / "example-robot-data" / "robots" / ROBOTS[robot_id]
    if robot_id in REFUSED_AS_GIVEN:
        # Refused, naming the joint and its missing leader; the other checks run on the corrected copy. When
        # handarm accepts it, this fails: take the robot out of REFUSED_AS_GIVEN and CORRECTIONS.
        with pytest.raises(handarm.ModelError, match=re.escape(REFUSED_AS_GIVEN[robot_id])):
            handarm.Model.from_urdf(str(path), package_paths=[str(share)])
        return
    model = handarm.Model.from_urdf(str(path), package_paths=[str(share)])
    links = [link.get("name") for link in ET.parse(path).getroot().findall("link")]
    assert sorted(model.frame_names) == sorted(links)
    assert model.nq > 0


@pytest.mark.parametrize("robot", sorted(ROBOTS), indirect=True)
def test_fk_of_every_link_equals_pinocchio(robot, pinocchio):
    model = robot.model
    configs = robot.random_qs(FK_CONFIGS, "fk")
    frames = model.frame_names
    reply = pinocchio.ask(urdf=str(robot.urdf), joints=model.joint_names, configs=[q.tolist() for q in configs],
                          links=frames)
    assert sorted(model.joint_names) == sorted(reply["independent"]), "the independent joints differ"
    worst_p, worst_r = (0.0, ""), (0.0, "")
    for q, theirs in zip(configs, reply["poses"]):
        for f, name in enumerate(frames):
            ep, er = pose_errors(model.fk(q, f), np.asarray(theirs[f]).reshape(4, 4))
            worst_p, worst_r = max(worst_p, (ep, name)), max(worst_r, (er, name))
    print(f"\n{robot.id}: FK of {len(frames)} links at {FK_CONFIGS} q (nq {model.nq}, {len(robot.mimics)} mimic) "
          f"against Pinocchio: max {worst_p[0]:.1e} m ({worst_p[1]}), {worst_r[0]:.1e} rad "
          f"({worst_r[1]})")
    assert worst_p[0] <= FK_TOLERANCE and worst_r[0] <= FK_TOLERANCE, (worst_p, worst_r)


@pytest.mark.parametrize("robot", sorted(ROBOTS), indirect=True)
def test_default_ik_solves_reachable_targets_of_every_tip(robot, pinocchio):
    model = robot.model
    failures = []
    for tip in robot.tips():
        frame, moving = model.frame_index(tip), robot.independent_joints(tip)
        targets = [model.fk(q, frame) for q in robot.random_qs(IK_TARGETS, tip)]
        answers, statuses, call_us = [], [], []
        for target in targets:
            start = time.perf_counter()
            result = handarm.ik(model, tip, target, options=handarm.SolveOptions(**IK_OPTIONS))
            call_us.append((time.perf_counter() - start) * 1e6)
            answers.append(np.asarray(result.q))
            statuses.append(result.status)
        reply = pinocchio.ask(urdf=str(robot.urdf), joints=model.joint_names, configs=[q.tolist() for q in answers],
                              links=[tip])
        solved = 0
        for target, q, status, pose in zip(targets, answers, statuses, reply["poses"]):
            ep, er = pose_errors(np.asarray(pose[0]).reshape(4, 4), target)
            within = np.all(q[moving] >= robot.lower[moving]) and np.all(q[moving] <= robot.upper[moving])
            solved += status == "converged" and within and ep <= IK_TOLERANCE and er <= IK_TOLERANCE
        chain = sum(kind != "fixed" for _, kind in robot.path(tip))
        missed = ", ".join(f"{statuses.count(s)} {s}" for s in sorted(set(statuses)) if s != "converged")
        print(f"\n{robot.id}: {tip} ({chain} joints on its path): {solved}/{len(targets)} solved "
              f"({100 * solved / len(targets):.1f} %), Python call median {statistics.median(call_us):.0f} us, "
              f"max {max(call_us):.0f} us{'; ' + missed if missed else ''}", end="")
        if solved < IK_SHARE * len(targets) - 1e-9:
            failures.append(f"{tip}: {solved}/{len(targets)}")
    print()
    assert not failures, f"below {100 * IK_SHARE} % solved: {failures}"
