"""The finger paper's Fig. 3 solve (Bensalah et al., section V): MSDLS on the Shadow index finger of Table I from
q = (-3, 0, 0, 0) rad, Dx_max = 1 mm, towards the end of the singular arc on which only q1 changes
(q = (-0.38467, 0, 0, 0), 181.5291 mm away), the joint limits ignored as in the paper. The same solve as
tools/finger_figures.sh's handarm-kin ik --trace.

    PYTHONPATH=build/python /usr/bin/python3 examples/finger_fig3.py

Fails (exit 1) unless the solve converges to 0.08 mm, staying on the arc: q2..q4 stay 0 and q1 ends at -0.38467,
in no fewer iterations than 181.5291 mm / Dx_max (no step is longer than 1 mm)."""
import os
import sys

import numpy as np

import handarm

CONFIGS = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "configs")


def main():
    finger = handarm.Model.from_urdf(os.path.join(CONFIGS, "robots", "shadow_index.urdf"))
    start = np.array([-3.0, 0, 0, 0])
    goal = finger.fk(np.array([-0.38467, 0, 0, 0]), "fftip")[:3, 3]
    distance_mm = 1e3 * np.linalg.norm(goal - finger.fk(start, "fftip")[:3, 3])
    result = handarm.ik(finger, "fftip", goal, solver="msdls", q0=start, position_only=True, max_step=0.001,
                        position_tolerance=8e-5, max_iterations=100000, respect_position_limits=False, restarts=0,
                        time_budget_us=float("inf"), stall_iterations=0)
    print(f"Fig. 3: msdls from q = {start} over {distance_mm:.4f} mm: {result.status} in {result.iterations} "
          f"iterations, error {1e3 * result.position_error:.4f} mm, q = {np.round(result.q, 5)}")
    on_arc = np.all(np.abs(result.q[1:]) < 1e-9) and abs(result.q[0] + 0.38467) < 1e-3
    if not (result.status == "converged" and result.position_error <= 8e-5 and on_arc and
            abs(distance_mm - 181.5291) < 1e-3 and result.iterations >= distance_mm / 1.0):
        print("finger_fig3: not the paper's solve", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
