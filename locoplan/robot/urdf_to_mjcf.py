"""Write locoplan/robot/hyq.xml (MJCF) from HyQ's URDF.

Run once, by hand, when the URDF changes:  python -m locoplan.robot.urdf_to_mjcf URDF OUT.xml
Bodies, joint frames, axes, limits, masses, centres of mass and inertias are copied from the
URDF unchanged; meshes are replaced by primitive collision shapes (a box for the trunk,
capsules for the legs, spheres for the feet); joints get torque motors limited to the URDF's
effort limit. The free joint of the trunk replaces the URDF's floating_base.
"""

from __future__ import annotations

import sys
import xml.etree.ElementTree as ET

import numpy as np
from scipy.spatial.transform import Rotation

LEGS = ("lf", "rf", "lh", "rh")
FOOT_RADIUS = 0.02175  # [m] paper.md section 9
TRUNK_HALF = (0.40, 0.14, 0.08)  # [m] trunk collision box half sizes (our choice: fits the hips)
THIGH_RADIUS = 0.04  # [m] our choice
SHANK_RADIUS = 0.02  # [m] our choice


def _vec(s: str | None, n: int = 3) -> np.ndarray:
    return np.zeros(n) if s is None else np.array([float(v) for v in s.split()])


def _find(el: ET.Element, tag: str) -> ET.Element:
    """The child element ``tag`` of ``el``, which the URDF must have."""
    found = el.find(tag)
    if found is None:
        raise ValueError(f"URDF: <{el.tag} name={el.get('name')!r}> has no <{tag}>")
    return found


def _attr(el: ET.Element, name: str) -> str:
    """The attribute ``name`` of ``el``, which the URDF must have."""
    value = el.get(name)
    if value is None:
        raise ValueError(f"URDF: <{el.tag}> has no attribute {name!r}")
    return value


def _fmt(a) -> str:
    return " ".join(f"{float(v):.10g}" for v in a)


def _quat(rpy: np.ndarray) -> np.ndarray:
    x, y, z, w = Rotation.from_euler("xyz", rpy).as_quat()  # URDF rpy: fixed-axis x, y, z
    return np.array([w, x, y, z])


def convert(urdf_path: str) -> str:
    root = ET.parse(urdf_path).getroot()
    links = {_attr(lk, "name"): lk for lk in root.findall("link")}
    joints = root.findall("joint")
    children: dict[str, list[ET.Element]] = {}
    for j in joints:
        children.setdefault(_attr(_find(j, "parent"), "link"), []).append(j)

    def inertial(link: str, indent: str) -> str:
        ine = _find(links[link], "inertial")
        m = float(_attr(_find(ine, "mass"), "value"))
        if m <= 0:
            return ""
        o = ine.find("origin")
        pos = _vec(o.get("xyz") if o is not None else None)
        rpy = _vec(o.get("rpy") if o is not None else None)
        i = _find(ine, "inertia").attrib
        full = [float(i[k]) for k in ("ixx", "iyy", "izz", "ixy", "ixz", "iyz")]
        quat = "" if not rpy.any() else f' quat="{_fmt(_quat(rpy))}"'
        return (
            f'{indent}<inertial pos="{_fmt(pos)}"{quat} mass="{m:.10g}" '
            f'fullinertia="{_fmt(full)}"/>\n'
        )

    def geoms(link: str, indent: str) -> str:
        leg, _, part = link.partition("_")
        if part == "upperleg":
            return (
                f'{indent}<geom name="{leg}_thigh" class="leg" type="capsule" '
                f'fromto="0.05 0 0 0.33 0 0" size="{THIGH_RADIUS}"/>\n'
            )
        if part == "lowerleg":
            return (
                f'{indent}<geom name="{leg}_shank" class="leg" type="capsule" '
                f'fromto="0.03 0 0 0.29 0 0" size="{SHANK_RADIUS}"/>\n'
            )
        return ""

    def body(joint: ET.Element, indent: str) -> str:
        child = _attr(_find(joint, "child"), "link")
        o = _find(joint, "origin")
        pos, rpy = _vec(o.get("xyz")), _vec(o.get("rpy"))
        if joint.get("type") == "fixed":  # the foot frame: a site and the foot sphere
            leg = child.split("_")[0]
            return (
                f'{indent}<site name="{child}" pos="{_fmt(pos)}" size="0.01"/>\n'
                f'{indent}<geom name="{child}" class="foot" type="sphere" pos="{_fmt(pos)}" '
                f'size="{FOOT_RADIUS}"/>\n'
                if leg in LEGS
                else ""
            )
        lim = _find(joint, "limit")
        axis = _vec(_find(joint, "axis").get("xyz"))
        out = f'{indent}<body name="{child}" pos="{_fmt(pos)}" quat="{_fmt(_quat(rpy))}">\n'
        out += inertial(child, indent + "  ")
        out += (
            f'{indent}  <joint name="{_attr(joint, "name")}" type="hinge" axis="{_fmt(axis)}" '
            f'range="{float(_attr(lim, "lower")):.10g} {float(_attr(lim, "upper")):.10g}"/>\n'
        )
        out += geoms(child, indent + "  ")
        for j in children.get(child, []):
            out += body(j, indent + "  ")
        return out + f"{indent}</body>\n"

    motors = []
    for j in joints:
        if j.get("type") == "revolute":
            eff = float(_attr(_find(j, "limit"), "effort"))
            name = _attr(j, "name")
            motors.append(
                f'    <motor name="{name.replace("_joint", "")}" joint="{name}" '
                f'ctrlrange="{-eff:.10g} {eff:.10g}"/>'
            )
    trunk = "trunk"
    legs_xml = "".join(body(j, "      ") for j in children.get(trunk, []))
    return f"""<!-- HyQ, generated from hyq.urdf (hyq-description, Apache-2.0) by
     locoplan/robot/urdf_to_mjcf.py: do not edit by hand. Masses, inertias, joint frames, axes
     and limits are the URDF's; collision shapes are primitives (meshes not included). -->
<mujoco model="hyq">
  <compiler angle="radian" inertiafromgeom="false" autolimits="true"/>
  <option timestep="0.001" integrator="implicitfast"/>
  <default>
    <joint damping="0.5" limited="true"/>
    <!-- No friction here: the scene gives the terrain geom the highest priority, so every
         contact takes the terrain's friction (sim.friction, locoplan/terrain/scene.py). -->
    <geom contype="0" conaffinity="1" condim="3" rgba="0.6 0.6 0.65 1"/>
    <default class="leg"><geom rgba="0.3 0.3 0.35 1"/></default>
    <default class="foot"><geom rgba="0.1 0.1 0.1 1"/></default>
    <motor ctrllimited="true"/>
  </default>
  <worldbody>
    <body name="{trunk}" pos="0 0 0.6">
      <freejoint name="floating_base"/>
{inertial(trunk, "      ")}      <geom name="trunk" type="box" size="{_fmt(TRUNK_HALF)}"/>
      <site name="imu" pos="0 0 0" size="0.01"/>
{legs_xml}    </body>
  </worldbody>
  <actuator>
{chr(10).join(motors)}
  </actuator>
</mujoco>
"""


if __name__ == "__main__":
    src, dst = sys.argv[1], sys.argv[2]
    with open(dst, "w") as fh:
        fh.write(convert(src))
