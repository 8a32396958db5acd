#!/usr/bin/env python3
"""The box trial of `agent bench` in MuJoCo, with the public Robotiq 3-finger URDF, interleaved
with `agent bench --hands robotiq` so that both are measured in the same minutes of a shared
machine whose speed drifts.

The MuJoCo model: the URDF's links, masses and collision meshes (MuJoCo takes their convex
hulls), no hand self-collision (as in the agent), each finger's three joints driven by one fixed
tendon against joint springs (stiffer towards the tip, so the finger curls proximal first), the
scissor joints held by position servos, and a slide joint that lifts the hand. The 6 cm, 0.1 kg
box with friction 0.5 on the ground as the agent's built-in box. The procedure as the agent's
trial: 0.3 s settle, 3 s closing, the lift of 0.2 m over 1 s (minimum jerk), 0.5 s hold; 1 ms
steps, the controls set every 10 ms; MuJoCo's default solver (Newton) and the implicitfast
integrator. The open fingertips start 4 mm above the ground, as in the agent's default grasp.

    pip install mujoco
    python3 hands/robotiq/bench/mujoco_box.py --agent target/release/agent --rounds 5
"""

import argparse
import json
import os
import re
import subprocess
import tempfile
import time

import mujoco
import numpy as np

FINGERS = ["1", "2", "middle"]
# (lower, upper, stiffness N·m/rad) of joints 1, 2, 3 of each finger.
FINGER_JOINTS = [(0.0, 1.22, 0.02), (0.0, 1.57, 0.04), (-0.96, 0.96, 0.06)]
TENDON_TORQUE = 2.0  # N·m at full closing
STEP = 0.001
CONTROL_STEP = 0.01


def mjcf(package, height):
    """The gripper (fingers down, palm `height` above the ground), the ground and the box."""
    urdf = open(os.path.join(package, "cfg", "robotiq-3f-gripper_articulated.urdf")).read()
    urdf = urdf.replace("package://robotiq_3f_gripper_visualization/", package + "/")
    urdf = re.sub(
        r"(<robot[^>]*>)",
        r'\1<mujoco><compiler strippath="false" discardvisual="true" '
        r'balanceinertia="true" fusestatic="false"/></mujoco>',
        urdf,
        count=1,
    )
    converted = os.path.join(tempfile.gettempdir(), f"robotiq_3f_mujoco_{os.getpid()}.xml")
    mujoco.mj_saveLastXML(converted, mujoco.MjModel.from_xml_string(urdf))
    xml = open(converted).read()
    os.remove(converted)

    xml = xml.replace('type="mesh"', 'type="mesh" contype="1" conaffinity="0"')
    # The palm's y axis (along the fingers) turned to point down, under a lifting slide.
    xml = xml.replace(
        '<body name="palm">',
        f'<body name="lift" pos="0 0 {height}">'
        '<joint name="lift" type="slide" axis="0 0 1" damping="50"/>'
        '<inertial pos="0 0 0" mass="1" diaginertia="0.01 0.01 0.01"/>'
        '<body name="palm" quat="0.7071068 -0.7071068 0 0">',
        1,
    )
    end = xml.rindex("</worldbody>")
    xml = xml[:end] + "</body>" + xml[end:]
    xml = xml.replace(
        "<worldbody>",
        '<worldbody><geom name="ground" type="plane" size="5 5 0.1" friction="0.5"/>'
        '<body name="box" pos="0 0 0.031"><freejoint/>'
        '<geom type="box" size="0.03 0.03 0.03" mass="0.1" friction="0.5"/></body>',
        1,
    )
    for f in FINGERS:
        for j, (lower, upper, k) in enumerate(FINGER_JOINTS, start=1):
            xml = re.sub(
                rf'<joint name="finger_{f}_joint_{j}" range="[^"]*"',
                f'<joint name="finger_{f}_joint_{j}" range="{lower} {upper}" '
                f'stiffness="{k}" damping="0.005"',
                xml,
            )
    tendons = "".join(
        f'<fixed name="tendon_{f}">'
        + "".join(f'<joint joint="finger_{f}_joint_{j}" coef="1"/>' for j in (1, 2, 3))
        + "</fixed>"
        for f in FINGERS
    )
    actuators = "".join(
        f'<motor name="tendon_{f}" tendon="tendon_{f}" ctrlrange="0 {TENDON_TORQUE}"/>'
        for f in FINGERS
    )
    actuators += '<position name="lift" joint="lift" kp="20000" dampratio="1"/>'
    actuators += "".join(
        f'<position joint="palm_finger_{f}_joint" kp="200"/>' for f in ("1", "2")
    )
    xml = xml.replace(
        "</worldbody>",
        f"</worldbody><tendon>{tendons}</tendon><actuator>{actuators}</actuator>",
        1,
    )
    return xml.replace(
        '<compiler angle="radian"/>',
        f'<compiler angle="radian"/><option timestep="{STEP}" integrator="implicitfast"/>',
        1,
    )


def lowest_hand_point(model):
    """The lowest point of the hand's collision meshes, m."""
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    box = model.body("box").id
    lowest = np.inf
    for g in range(model.ngeom):
        mesh = model.geom_dataid[g]
        if model.geom_type[g] != mujoco.mjtGeom.mjGEOM_MESH or model.geom_bodyid[g] == box:
            continue
        start, count = model.mesh_vertadr[mesh], model.mesh_vertnum[mesh]
        vertices = model.mesh_vert[start : start + count]
        world = vertices @ data.geom_xmat[g].reshape(3, 3).T + data.geom_xpos[g]
        lowest = min(lowest, world[:, 2].min())
    return lowest


def build(package):
    probe = 0.3
    low = lowest_hand_point(mujoco.MjModel.from_xml_string(mjcf(package, probe)))
    return mujoco.MjModel.from_xml_string(mjcf(package, probe - low + 0.004))


def trial(model):
    """One box trial: (simulated s, wall s, the box's rise in m)."""
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    box = model.body("box").id
    z0 = data.xpos[box][2]
    tendons = [model.actuator(f"tendon_{f}").id for f in FINGERS]
    lift = model.actuator("lift").id
    steps_per_control = round(CONTROL_STEP / STEP)
    simulated = 0.0

    def run(duration, control):
        nonlocal simulated
        for k in range(round(duration / CONTROL_STEP)):
            control(k * CONTROL_STEP)
            mujoco.mj_step(model, data, nstep=steps_per_control)
            simulated += steps_per_control * STEP

    def close(t):
        data.ctrl[tendons] = TENDON_TORQUE * min(1.0, t / 1.0)

    def raise_hand(t):
        s = min(1.0, t / 1.0)
        data.ctrl[lift] = 0.2 * s**3 * (10 - 15 * s + 6 * s * s)

    start = time.perf_counter()
    run(0.3, lambda t: None)
    run(3.0, close)
    run(1.0, raise_hand)
    run(0.5, lambda t: None)
    return simulated, time.perf_counter() - start, data.xpos[box][2] - z0


def agent_box_rtf(agent, repeat):
    out = subprocess.run(
        [agent, "bench", "--hands", "robotiq", "--repeat", str(repeat), "--json"],
        check=True,
        capture_output=True,
        text=True,
    ).stdout
    return next(r["rtf"] for r in json.loads(out) if "box" in r["scenario"])


def main():
    here = os.path.dirname(os.path.abspath(__file__))
    default_data = os.path.join(here, "..", "..", "..", "..", "shared", "data")
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--data", default=default_data, help="the shared data directory")
    parser.add_argument("--agent", help="an agent binary to measure between MuJoCo's runs")
    parser.add_argument("--rounds", type=int, default=3)
    parser.add_argument("--repeat", type=int, default=5, help="runs per round (the median)")
    args = parser.parse_args()
    package = os.path.realpath(
        os.path.join(args.data, "hands", "robotiq-3f", "robotiq_3f_gripper_visualization")
    )
    model = build(package)
    print(f"MuJoCo {mujoco.__version__}, {model.nv} DoF (the hand {model.nv - 7})")
    for r in range(args.rounds):
        runs = [trial(model) for _ in range(args.repeat)]
        rtf = float(np.median([s / w for s, w, _ in runs]))
        rise = runs[0][2]
        line = f"round {r + 1}: MuJoCo {rtf:.1f}x real time (box rose {rise:.3f} m)"
        if args.agent:
            ours = agent_box_rtf(args.agent, args.repeat)
            line += f", agent {ours:.1f}x, ratio {ours / rtf:.2f}"
        print(line, flush=True)


if __name__ == "__main__":
    main()
