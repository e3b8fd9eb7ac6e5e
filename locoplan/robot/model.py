"""The robot as both engines see it: one MJCF read by MuJoCo and by Pinocchio.

RobotModel is immutable: the MuJoCo model, the Pinocchio model, the joint and actuator indices
of each leg (mapped by name, never by index), the nominal posture and what the planner needs
from it (nominal feet in the base frame, CoM height, mass, centroidal inertia).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import mujoco
import numpy as np
from numpy.typing import NDArray

from locoplan.errors import ConfigError
from locoplan.paths import robot_xml


@dataclass(frozen=True)
class LegIndex:
    """Indices of one leg's three joints in MuJoCo's qpos, qvel and ctrl vectors."""

    name: str
    qpos: NDArray  # (3,) int
    qvel: NDArray  # (3,) int
    ctrl: NDArray  # (3,) int
    site: int      # foot site id (the scene adds no sites: valid in the scene too)
    foot: str      # name of the foot site and geom


@dataclass(frozen=True)
class RobotModel:
    """Kinematic and inertial facts of the robot at its nominal posture.

    nominal_feet: leg -> (3,) foot centre in the base (trunk) frame [m] at the nominal posture;
    base_height [m]: trunk origin above the ground (foot soles) when standing nominally;
    com_offset (3,) [m]: whole-body CoM in the base frame at the nominal posture;
    mass [kg]; inertia (3, 3) [kg m^2]: centroidal inertia at the nominal posture (Pinocchio);
    hips: leg -> (3,) hip (HAA axis) in the base frame [m]; hfe_offset [m]: HAA axis to HFE
    joint; leg_reach [m]: the HFE-to-foot-centre distance the planner lets a leg stretch to
    (robot config); thigh, shank [m]: HFE to KFE and KFE to foot centre; hfe_range: leg -> (lo,
    hi) HFE angles [rad] the planner keeps a leg within (the joint's range less
    robot.hfe_margin); knee_sign: leg -> +1 if the knee points backward (HFE = foot direction +
    knee angle), -1 if forward; hfe_limits: leg -> (lo, hi) the HFE joint's range itself [rad].
    """

    name: str
    xml_path: Path
    legs: tuple[str, ...]
    leg_index: dict[str, LegIndex]
    trunk_body: int
    nominal_q: dict[str, NDArray]
    nominal_feet: dict[str, NDArray]
    foot_radius: float
    base_height: float
    com_offset: NDArray
    mass: float
    inertia: NDArray
    torque_limit: float
    hips: dict[str, NDArray]
    hfe_offset: float
    leg_reach: float
    thigh: float
    shank: float
    hfe_range: dict[str, NDArray]
    knee_sign: dict[str, float]
    hfe_limits: dict[str, NDArray]
    shank_radius: float = 0.0
    thigh_radius: float = 0.0

    @property
    def com_height(self) -> float:
        """[m] CoM height above the foot soles at the nominal posture (pendulum length h)."""
        return float(self.base_height + self.com_offset[2])

    def mj_model(self) -> mujoco.MjModel:
        return mujoco.MjModel.from_xml_path(str(self.xml_path))

    def nominal_qpos(
        self, m: mujoco.MjModel, base_pos: NDArray, base_quat: NDArray | None = None
    ) -> NDArray:
        """A MuJoCo qpos of model m: base at base_pos [m], legs at the nominal posture."""
        q = m.qpos0.copy()
        q[0:3] = base_pos
        q[3:7] = [1, 0, 0, 0] if base_quat is None else base_quat
        for leg in self.legs:
            q[self.leg_index[leg].qpos] = self.nominal_q[leg]
        return q


def resolve_xml(xml: str) -> Path:
    p = Path(xml)
    if p.suffix == ".xml" or "/" in xml:
        if not p.is_file():
            raise ConfigError(f"robot.xml '{xml}'", "expected an existing MJCF file")
        return p.resolve()
    p = robot_xml(xml)
    if not p.is_file():
        raise ConfigError(f"robot.xml '{xml}'", f"expected a robot shipped in {p.parent}")
    return p


def _robot_number(cfg, key: str, unit: str, positive: bool = True) -> float:
    """``robot.<key>`` as a float: finite and > 0 (``positive``) or >= 0, else a one-line
    ConfigError naming it."""
    v = cfg.get(key)
    if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v) or (
            v <= 0 if positive else v < 0):
        raise ConfigError(f"robot.{key} {v!r}",
                          f"expected a {'positive number' if positive else 'number >= 0'}{unit}")
    return float(v)


def load_robot(cfg) -> RobotModel:
    """Build a RobotModel from the ``robot`` config group (its numbers checked first: a
    one-line ConfigError naming the key)."""
    import pinocchio as pin

    foot_r = _robot_number(cfg, "foot_radius", " [m]")
    torque_limit = _robot_number(cfg, "torque_limit", " [N m]")
    leg_reach = _robot_number(cfg, "leg_reach", " [m]")
    margin = _robot_number(cfg, "hfe_margin", " [rad]", positive=False)
    path = resolve_xml(str(cfg.xml))
    m = mujoco.MjModel.from_xml_path(str(path))
    legs = tuple(str(leg) for leg in cfg.legs)
    idx: dict[str, LegIndex] = {}
    for leg in legs:
        jids = []
        for j in ("haa", "hfe", "kfe"):
            jid = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, f"{leg}_{j}_joint")
            if jid < 0:
                raise ConfigError(f"robot '{cfg.name}'", f"expected joint {leg}_{j}_joint")
            jids.append(jid)
        acts = []
        for jid in jids:
            a = [i for i in range(m.nu) if m.actuator_trnid[i, 0] == jid]
            if not a:
                raise ConfigError(f"robot '{cfg.name}'",
                                  f"no actuator on joint {m.joint(jid).name}")
            acts.append(a[0])
        site_name = str(cfg.foot_site).format(leg=leg)
        sid = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_SITE, site_name)
        gid = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, site_name)
        if sid < 0 or gid < 0:
            raise ConfigError(f"robot '{cfg.name}'", f"expected a site and a geom '{site_name}'")
        idx[leg] = LegIndex(
            leg,
            np.array([m.jnt_qposadr[j] for j in jids]),
            np.array([m.jnt_dofadr[j] for j in jids]),
            np.array(acts),
            sid,
            site_name,
        )
    trunk = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, str(cfg.trunk_body))
    nominal_q = {}
    for leg in legs:
        q = cfg.nominal_q.get(leg) if hasattr(cfg.nominal_q, "get") else None
        if (q is None or isinstance(q, str) or not hasattr(q, "__len__") or len(q) != 3
                or not all(isinstance(v, (int, float)) and not isinstance(v, bool)
                           and math.isfinite(v) for v in q)):
            raise ConfigError(f"robot.nominal_q.{leg} {q!r}",
                              "expected a list of 3 joint angles [rad] (HAA, HFE, KFE)")
        nominal_q[leg] = np.array(q, dtype=float)

    d = mujoco.MjData(m)
    d.qpos[:] = m.qpos0
    d.qpos[0:7] = [0, 0, 0, 1, 0, 0, 0]
    for leg in legs:
        d.qpos[idx[leg].qpos] = nominal_q[leg]
    mujoco.mj_kinematics(m, d)
    mujoco.mj_comPos(m, d)
    feet = {leg: d.site_xpos[idx[leg].site].copy() for leg in legs}
    hips = {leg: d.xanchor[mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT,
                                              f"{leg}_haa_joint")].copy() for leg in legs}
    hfe = [d.xanchor[mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, f"{leg}_hfe_joint")]
           for leg in legs]
    hfe_offset = float(np.mean([np.linalg.norm(h - hips[leg])
                                for h, leg in zip(hfe, legs, strict=True)]))
    kfe_id = {leg: mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, f"{leg}_kfe_joint")
              for leg in legs}
    thigh = float(np.mean([np.linalg.norm(d.xanchor[kfe_id[leg]] - h)
                           for h, leg in zip(hfe, legs, strict=True)]))
    shank = float(np.mean([np.linalg.norm(feet[leg] - d.xanchor[kfe_id[leg]]) for leg in legs]))
    hfe_range, hfe_limits = {}, {}
    for leg in legs:
        lo, hi = m.jnt_range[mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, f"{leg}_hfe_joint")]
        if lo + margin >= hi - margin:
            raise ConfigError(f"robot.hfe_margin {margin:g}",
                              f"expected less than half the {leg} HFE range "
                              f"[{lo:.3f}, {hi:.3f}] rad")
        hfe_range[leg] = np.array([lo + margin, hi - margin])
        hfe_limits[leg] = np.array([lo, hi])
    knee_sign = {leg: -float(np.sign(nominal_q[leg][2])) for leg in legs}
    radius = {}
    for part in ("shank", "thigh"):
        ids = [mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, f"{leg}_{part}") for leg in legs]
        radius[part] = max([float(m.geom_size[g][0]) for g in ids if g >= 0], default=0.0)
    base_height = float(-np.mean([f[2] for f in feet.values()]) + foot_r)
    com = d.subtree_com[trunk].copy()

    pm = pin.buildModelFromMJCF(str(path))
    pd = pm.createData()
    q = _mj_to_pin_q(m, pm, d.qpos)
    pin.ccrba(pm, pd, q, np.zeros(pm.nv))
    inertia = np.array(pd.Ig.inertia)
    model = RobotModel(
        name=str(cfg.name),
        xml_path=path,
        legs=legs,
        leg_index=idx,
        trunk_body=trunk,
        nominal_q=nominal_q,
        nominal_feet=feet,
        foot_radius=foot_r,
        base_height=base_height,
        com_offset=com,
        mass=float(m.body_mass.sum()),
        inertia=inertia,
        torque_limit=torque_limit,
        hips=hips,
        hfe_offset=hfe_offset,
        leg_reach=leg_reach,
        thigh=thigh,
        shank=shank,
        hfe_range=hfe_range,
        knee_sign=knee_sign,
        hfe_limits=hfe_limits,
        shank_radius=radius["shank"],
        thigh_radius=radius["thigh"],
    )
    return model


def _mj_to_pin_q(m: mujoco.MjModel, pm, qpos: NDArray) -> NDArray:
    """MuJoCo qpos -> Pinocchio q, joints mapped by name (free joint quaternion wxyz -> xyzw)."""
    q = np.zeros(pm.nq)
    for jid in range(1, pm.njoints):
        name = pm.names[jid]
        mj = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, name)
        a, iq = m.jnt_qposadr[mj], pm.joints[jid].idx_q
        if m.jnt_type[mj] == mujoco.mjtJoint.mjJNT_FREE:
            q[iq:iq + 3] = qpos[a:a + 3]
            w, x, y, z = qpos[a + 3:a + 7]
            q[iq + 3:iq + 7] = [x, y, z, w]
        else:
            q[iq] = qpos[a]
    return q
