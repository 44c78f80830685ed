"""Pinocchio's side of test_example_robot_data.py, run with build/venv's python: pin 4.1.0 needs numpy 2, which
handarm's module (built with Debian's pybind11 2.10 for Debian's numpy 1.24) cannot share a process with.

One JSON request per line on stdin, one JSON answer per line on stdout (floats as repr: exact both ways):
  {"urdf": PATH, "joints": [NAME...], "configs": [[VALUE...]...], "links": [NAME...]}
    -> {"independent": [NAME...], "poses": [[[16 numbers: the 4 x 4 pose, row-major] per link] per config]}
       or {"error": MESSAGE}
  {"quit": true} ends it.
`joints` names the values of each config (handarm's independent joints, in its q order); every joint of
Pinocchio's model with a coordinate must be among them. The model is pin.buildModelFromUrdf(urdf, mimic=True):
Pinocchio computes each mimic joint from its leader (a JointModelMimic has no coordinate of its own), and
`independent` lists the joints that have one. A continuous joint is (cos, sin) in Pinocchio's q.
"""
import json
import math
import sys

import numpy as np
import pinocchio as pin

_models = {}


def answer(request):
    urdf = request["urdf"]
    if urdf not in _models:
        model = pin.buildModelFromUrdf(urdf, mimic=True)
        _models[urdf] = (model, model.createData())
    model, data = _models[urdf]
    moving = [j for j in range(1, model.njoints) if model.joints[j].nq > 0]
    links = []
    for name in request["links"]:
        if not model.existBodyName(name):
            raise ValueError(f"Pinocchio's model has no link '{name}'")
        links.append(model.getBodyId(name))
    poses = []
    for config in request["configs"]:
        values = dict(zip(request["joints"], config))
        q = pin.neutral(model)
        for j in moving:
            joint, name = model.joints[j], model.names[j]
            if name not in values:
                raise ValueError(f"no value for Pinocchio's joint '{name}'")
            if joint.nq == 1:
                q[joint.idx_q] = values[name]
            elif joint.nq == 2:  # continuous (revolute unbounded)
                q[joint.idx_q], q[joint.idx_q + 1] = math.cos(values[name]), math.sin(values[name])
            else:
                raise ValueError(f"joint '{name}' of nq {joint.nq}: not a 1-DoF joint")
        pin.framesForwardKinematics(model, data, q)
        poses.append([np.asarray(data.oMf[f].homogeneous).reshape(-1).tolist() for f in links])
    return {"independent": [model.names[j] for j in moving], "poses": poses}


def main():
    for line in sys.stdin:
        request = json.loads(line)
        if request.get("quit"):
            break
        try:
            reply = answer(request)
        except Exception as e:  # noqa: BLE001 -- every failure goes back to the test, which names it
            reply = {"error": f"{type(e).__name__}: {e}"}
        sys.stdout.write(json.dumps(reply) + "\n")
        sys.stdout.flush()


if __name__ == "__main__":
    main()
