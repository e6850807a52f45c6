#!/usr/bin/env python3
"""The floating-base oracle (tests/src/oracle_floating.rs) against Pinocchio on legged robots.

Not part of CI (needs a Python with Pinocchio and example-robot-data's URDFs). Usage:

    PYTHON=/path/to/venv/bin/python tests/pinocchio/floating_oracle.py [OUT_DIR] [STATES]

Two parts. First solo12, read through Pinocchio (below). Then the imported models: for solo12,
go1 and anymal, the vendored `iqv import-urdf --floating` output (tests/fixtures/floating/, so
the iqv side is the importer's model, not Pinocchio's) against Pinocchio's free-flyer model of
the same URDF; states in Pinocchio's joint order with the joint names, so the test maps them by
name; rows rnea (base wrench and joint torques), crba, gravity, energies, aba and the world pose
of every BODY frame (the iqv links and named frames are compared with those of the same name).
The ignored test `pinocchio_floating::pinocchio_imported` reads them and prints the largest
differences.

It loads solo12.urdf with Pinocchio's free flyer, writes the same robot as an iqv model
(`base: floating`, joint placements, axes and body inertias read from Pinocchio's model, so both
sides compute one model; the foot frames as named frames), draws random states (base position,
random unit quaternion, joint angles, v, v̇, τ) and writes Pinocchio's rnea, crba, generalized
gravity, kinetic and potential energy, aba and the LOCAL_WORLD_ALIGNED foot Jacobians,
positions and classical accelerations at v̇ = 0 (J̇ v), then runs the ignored test `oracle_floating::pinocchio_solo12`, which reads them and
prints the largest differences.
"""

import os
import subprocess
import sys

import numpy as np
import pinocchio as pin

def find_urdf(rel=os.path.join("solo_description", "robots", "solo12.urdf")):
    """A URDF of example-robot-data as the cmeel wheels install it (inside site-packages)."""
    for root in sys.path:
        p = os.path.join(root, "cmeel.prefix", "share", "example-robot-data", "robots", rel)
        if os.path.exists(p):
            return p
    sys.exit(f"{rel} not found (pip install example-robot-data)")


# The vendored imports (tests/fixtures/floating/MODELS.md) and their URDFs.
IMPORTED = [
    ("solo12", os.path.join("solo_description", "robots", "solo12.urdf")),
    ("go1", os.path.join("go1_description", "urdf", "go1.urdf")),
    ("anymal", os.path.join("anymal_b_simple_description", "robots", "anymal.urdf")),
]


def imported(out, n_states):
    """States and Pinocchio's results for the vendored imports, one directory each."""
    fixtures = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "fixtures",
                            "floating")
    for name, rel in IMPORTED:
        model = pin.buildModelFromUrdf(find_urdf(rel), pin.JointModelFreeFlyer())
        data = model.createData()
        d = os.path.join(out, name)
        os.makedirs(d, exist_ok=True)
        with open(os.path.join(fixtures, name + ".yaml")) as fh:
            text = fh.read()
        with open(os.path.join(d, "model.yaml"), "w") as fh:
            fh.write(text)
        for i in range(2, model.njoints):
            if model.joints[i].nq != 1 or model.joints[i].nv != 1:
                sys.exit(f"{name}: joint {model.names[i]} is not one-DOF")
        bodies = [(i, fr.name) for i, fr in enumerate(model.frames)
                  if fr.type == pin.FrameType.BODY]
        rng = np.random.default_rng(2025)
        lines = ["joints " + " ".join(model.names[i] for i in range(2, model.njoints)), ""]
        for _ in range(n_states):
            q = np.concatenate([rng.uniform(-1, 1, 3), np.zeros(4),
                                rng.uniform(-np.pi, np.pi, model.nq - 7)])
            quat = rng.normal(size=4)
            q[3:7] = quat / np.linalg.norm(quat)
            v = rng.uniform(-1, 1, model.nv)
            a = rng.uniform(-2, 2, model.nv)
            tau_r = rng.uniform(-3, 3, model.nv)
            tau = pin.rnea(model, data, q, v, a)
            M = pin.crba(model, data, q)
            M = np.triu(M) + np.triu(M, 1).T
            g = pin.computeGeneralizedGravity(model, data, q)
            T = pin.computeKineticEnergy(model, data, q, v)
            V = pin.computePotentialEnergy(model, data, q)
            aba = pin.aba(model, data, q, v, tau_r)
            pin.framesForwardKinematics(model, data, q)
            rows = {"q": q, "v": v, "a": a, "tau": tau, "g": g, "M": M.flatten(), "T": [T],
                    "V": [V], "tau_r": tau_r, "aba": aba}
            for i, frame in bodies:
                o = data.oMf[i]
                rows["P_" + frame] = np.concatenate([o.rotation.flatten(), o.translation])
            for k, x in rows.items():
                lines.append(k + " " + " ".join(repr(float(y)) for y in x))
            lines.append("")
        with open(os.path.join(d, "states.txt"), "w") as fh:
            fh.write("\n".join(lines))
        print(f"wrote {d}: {n_states} states, {len(bodies)} body frames (Pinocchio "
              f"{pin.__version__}, total mass {pin.computeTotalMass(model)!r} kg)")
    env = dict(os.environ, IQV_PIN_IMPORTED=os.path.abspath(out))
    subprocess.run(["cargo", "test", "-p", "iqv-tests", "--test", "pinocchio_floating", "--",
                    "--ignored", "pinocchio_imported", "--nocapture"], env=env, check=True)


def f(x):
    return repr(float(x))


def vec(v):
    return "[" + ", ".join(f(x) for x in v) + "]"


def inertia_yaml(I):
    return (f"{{ xx: {f(I[0,0])}, yy: {f(I[1,1])}, zz: {f(I[2,2])}, "
            f"xy: {f(I[0,1])}, xz: {f(I[0,2])}, yz: {f(I[1,2])} }}")


AXES = {"JointModelRX": [1, 0, 0], "JointModelRY": [0, 1, 0], "JointModelRZ": [0, 0, 1]}


def model_yaml(model):
    root = model.inertias[1]
    links = [f"  - {{ name: trunk, joint: base, mass: {f(root.mass)}, com: {vec(root.lever)}, "
             f"inertia: {inertia_yaml(root.inertia)} }}"]
    joints = []
    for i in range(2, model.njoints):
        name = model.names[i]
        kind = model.joints[i].shortname()
        if kind not in AXES:
            sys.exit(f"joint {name}: {kind} not handled")
        parent = "trunk" if model.parents[i] == 1 else model.names[model.parents[i]] + "_link"
        M = model.jointPlacements[i]
        rpy = pin.rpy.matrixToRpy(M.rotation)
        joints.append(f"  - {{ name: {name}, type: revolute, parent: {parent}, origin: "
                      f"{{ xyz: {vec(M.translation)}, rpy: {vec(rpy)} }}, axis: {AXES[kind]} }}")
        I = model.inertias[i]
        links.append(f"  - {{ name: {name}_link, joint: {name}, mass: {f(I.mass)}, "
                     f"com: {vec(I.lever)}, inertia: {inertia_yaml(I.inertia)} }}")
    frames = []
    feet = [fr for fr in model.frames if fr.name.endswith("_FOOT")]
    for fr in feet:
        link = model.names[fr.parentJoint] + "_link"
        rpy = pin.rpy.matrixToRpy(fr.placement.rotation)
        frames.append(f"  - {{ name: {fr.name.lower()}, link: {link}, origin: "
                      f"{{ xyz: {vec(fr.placement.translation)}, rpy: {vec(rpy)} }} }}")
    text = ("name: solo12_floating\ndoc: solo12 (example-robot-data, BSD-3) read through "
            f"Pinocchio {pin.__version__}'s free-flyer model\nbase: floating\n"
            "links:\n" + "\n".join(links) + "\njoints:\n" + "\n".join(joints) +
            "\nframes:\n" + "\n".join(frames) + "\n")
    return text, [fr.name for fr in feet]


def main():
    out = sys.argv[1] if len(sys.argv) > 1 else "target/pinocchio_floating"
    n_states = int(sys.argv[2]) if len(sys.argv) > 2 else 100
    os.makedirs(out, exist_ok=True)
    model = pin.buildModelFromUrdf(find_urdf(), pin.JointModelFreeFlyer())
    data = model.createData()
    text, feet = model_yaml(model)
    with open(os.path.join(out, "solo12_floating.yaml"), "w") as fh:
        fh.write(text)
    rng = np.random.default_rng(2024)
    lines = []
    for _ in range(n_states):
        q = np.concatenate([rng.uniform(-1, 1, 3), np.zeros(4), rng.uniform(-np.pi, np.pi, 12)])
        quat = rng.normal(size=4)
        q[3:7] = quat / np.linalg.norm(quat)
        v = rng.uniform(-1, 1, model.nv)
        a = rng.uniform(-2, 2, model.nv)
        tau_r = rng.uniform(-3, 3, model.nv)
        tau = pin.rnea(model, data, q, v, a)
        M = pin.crba(model, data, q)
        M = np.triu(M) + np.triu(M, 1).T
        g = pin.computeGeneralizedGravity(model, data, q)
        T = pin.computeKineticEnergy(model, data, q, v)
        V = pin.computePotentialEnergy(model, data, q)
        aba = pin.aba(model, data, q, v, tau_r)
        pin.forwardKinematics(model, data, q, v, np.zeros(model.nv))
        pin.computeJointJacobians(model, data, q)
        pin.updateFramePlacements(model, data)
        rows = {"q": q, "v": v, "a": a, "tau": tau, "g": g, "M": M.flatten(), "T": [T],
                "V": [V], "tau_r": tau_r, "aba": aba}
        for name in feet:
            fid = model.getFrameId(name)
            J = pin.getFrameJacobian(model, data, fid, pin.LOCAL_WORLD_ALIGNED)
            rows["J_" + name.lower()] = J.flatten()
            rows["p_" + name.lower()] = data.oMf[fid].translation
            acc = pin.getFrameClassicalAcceleration(model, data, fid, pin.LOCAL_WORLD_ALIGNED)
            rows["a_" + name.lower()] = np.concatenate([acc.linear, acc.angular])
        for k, x in rows.items():
            lines.append(k + " " + " ".join(repr(float(y)) for y in x))
        lines.append("")
    with open(os.path.join(out, "states.txt"), "w") as fh:
        fh.write("\n".join(lines))
    print(f"wrote {out}/solo12_floating.yaml and {n_states} states (Pinocchio {pin.__version__})")
    env = dict(os.environ, IQV_PIN_FLOATING=os.path.abspath(out))
    subprocess.run(["cargo", "test", "-p", "iqv-tests", "--test", "oracle_floating", "--",
                    "--ignored", "pinocchio_solo12", "--nocapture"], env=env, check=True)
    imported(os.path.join(out, "imported"), n_states)


if __name__ == "__main__":
    main()
