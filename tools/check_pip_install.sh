#!/usr/bin/env bash
# `pip install .` works: SOURCE installed into a new venv VENV (with the system's numpy; offline, no build
# isolation), then handarm imported from the venv, away from the source tree, solves the Puma's IK.
# The build goes to SOURCE/build-pip (setup.py), incremental and ccache-backed after the first time.
#   tools/check_pip_install.sh SOURCE VENV
set -euo pipefail
source=$1 venv=$2
rm -rf "$venv"
/usr/bin/python3 -m venv --system-site-packages "$venv"
start=$(date +%s)
"$venv/bin/python" -m pip install --no-build-isolation --no-deps --no-index --quiet "$source"
echo "check_pip_install: pip install took $(( $(date +%s) - start )) s"
cd "$venv"
"$venv/bin/python" - "$source/configs/robots/puma560.urdf" <<'PY'
import sys

import numpy as np

import handarm

assert handarm.__file__.startswith(sys.prefix), f"handarm imported from {handarm.__file__}, not the venv"
robot = handarm.Model.from_urdf(sys.argv[1])
target = robot.fk(np.array([0.3, -0.4, 0.5, 0.1, 0.6, -0.2]), "link6")
result = handarm.ik(robot, "link6", target, solver="dls")
assert result.status == "converged" and result.position_error < 1e-5, result
print(f"check_pip_install: {handarm.__file__}: {result}")
PY
