"""IK on the Puma 560 from Python: 200 random in-limit poses solved one call each and as one batch.

    PYTHONPATH=build/python /usr/bin/python3 examples/ik_puma.py

Fails (exit 1) unless every pose is solved to 1e-5 m and 1e-5 rad within the joint limits, as an independent
forward-kinematics check measures, and the batch gives the same q as the single calls."""
import os
import sys

import numpy as np

import handarm

CONFIGS = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "configs")


def rotation_angle(a, b):
    """The angle (rad) of the rotation from a to b (3 x 3)."""
    return float(np.arccos(np.clip((np.trace(a.T @ b) - 1) / 2, -1.0, 1.0)))


def main():
    robot = handarm.Model.from_urdf(os.path.join(CONFIGS, "robots", "puma560.urdf"))
    rng = np.random.default_rng(2026)
    goals = rng.uniform(robot.lower, robot.upper, size=(200, robot.nq))
    targets = np.array([robot.fk(q, "link6") for q in goals])
    solved = []
    for target in targets:
        result = handarm.ik(robot, "link6", target, solver="dls", seed=1)
        reached = robot.fk(result.q, "link6")
        position = float(np.linalg.norm(reached[:3, 3] - target[:3, 3]))
        angle = rotation_angle(reached[:3, :3], target[:3, :3])
        within = bool(np.all(result.q >= robot.lower) and np.all(result.q <= robot.upper))
        solved.append(result.status == "converged" and position <= 1e-5 and angle <= 1e-5 and within)
    batch = handarm.ik_batch(robot, "link6", targets, solver="dls", seed=1)
    singles = np.array([handarm.ik(robot, "link6", t, solver="dls", seed=1).q for t in targets])
    print(f"Puma 560, dls: {sum(solved)} of {len(solved)} poses solved within the limits; batch median "
          f"{np.median(batch['time_us']):.1f} us per solve")
    if not all(solved):
        print("ik_puma: not every pose was solved", file=sys.stderr)
        return 1
    if not np.array_equal(batch["q"], singles):
        print("ik_puma: the batch differs from the single solves", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
