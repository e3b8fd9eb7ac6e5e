"""How a trial ends: reached the goal, fell, stepped into a gap, timed out, diverged."""

from __future__ import annotations

import math

import mujoco

REASONS = ("reached_goal", "fell", "stepped_in_gap", "timeout", "diverged")


class OutcomeMonitor:
    """Checks the end conditions of a trial on the forward-computed MuJoCo state.

    fell: trunk origin less than fall_height [m] above the ground under it, |roll| or |pitch|
    beyond fall_angle [rad], or the trunk or a thigh touching the terrain. stepped_in_gap: a foot
    touches ground below the terrain's hole_below [m].
    """

    def __init__(self, m: mujoco.MjModel, robot, heightmap, sim_cfg) -> None:
        self.robot = robot
        self.hm = heightmap
        self.fall_height = float(sim_cfg.fall_height)
        self.fall_angle = float(sim_cfg.fall_angle)
        self.max_time = float(sim_cfg.max_time)
        self.terrain = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, "terrain")
        # Geom ids of the scene (the terrain shifts the robot's): look the feet up by name.
        self.feet = {
            mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, robot.leg_index[leg].foot): leg
            for leg in robot.legs
        }
        body_geoms = []
        for g in range(m.ngeom):
            name = mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_GEOM, g) or ""
            if name == "trunk" or name.endswith("_thigh"):
                body_geoms.append(g)
        self.body_geoms = set(body_geoms)
        self.m = m
        self.detail = ""  # what ended the trial, in words (trial.json's "detail")

    def _height(self, x: float, y: float) -> float:
        """HeightMap.height for one point, in plain floats (this runs every control tick)."""
        hm = self.hm
        ny, nx = hm.z.shape
        fx = min(max((x - hm.origin[0]) / hm.resolution, 0.0), nx - 1.0)
        fy = min(max((y - hm.origin[1]) / hm.resolution, 0.0), ny - 1.0)
        ix, iy = min(int(fx), nx - 2), min(int(fy), ny - 2)
        ax, ay = fx - ix, fy - iy
        z = hm.z
        return float((1 - ay) * ((1 - ax) * z[iy, ix] + ax * z[iy, ix + 1])
                     + ay * ((1 - ax) * z[iy + 1, ix] + ax * z[iy + 1, ix + 1]))

    def check(self, d: mujoco.MjData, com_x: float) -> str | None:
        """A reason from REASONS if the trial is over, else None."""
        tb = self.robot.trunk_body
        if com_x >= self.hm.goal_x:
            self.detail = f"CoM passed the goal x={self.hm.goal_x:.2f} m"
            return "reached_goal"
        base = d.xpos[tb]
        ground = self._height(float(base[0]), float(base[1]))
        R = d.xmat[tb]  # row-major 3 x 3
        roll = math.atan2(R[7], R[8])
        pitch = -math.asin(min(max(R[6], -1.0), 1.0))
        if base[2] - ground < self.fall_height:
            self.detail = f"trunk {base[2] - ground:.3f} m above the ground at x={base[0]:.2f} m"
            return "fell"
        if max(abs(roll), abs(pitch)) > self.fall_angle:
            self.detail = f"roll {roll:.2f} rad, pitch {pitch:.2f} rad at x={base[0]:.2f} m"
            return "fell"
        c = d.contact
        for i in range(d.ncon):
            g1, g2 = int(c.geom1[i]), int(c.geom2[i])
            other = g2 if g1 == self.terrain else g1 if g2 == self.terrain else -1
            if other < 0:
                continue
            if other in self.body_geoms:
                name = mujoco.mj_id2name(self.m, mujoco.mjtObj.mjOBJ_GEOM, other)
                self.detail = f"{name} touched the ground at x={c.pos[i][0]:.2f} m"
                return "fell"
            hole = self.hm.hole_below
            if other in self.feet and hole is not None and c.pos[i][2] < hole:
                x, y, z = c.pos[i]
                self.detail = f"{self.feet[other]} foot in a gap at ({x:.2f}, {y:.2f}, {z:.2f}) m"
                return "stepped_in_gap"
        if d.time >= self.max_time:
            self.detail = f"{self.max_time:.0f} s without reaching the goal"
            return "timeout"
        return None

    def foot_contacts(self, d: mujoco.MjData) -> dict[str, bool]:
        """Which feet touch the terrain now."""
        out = {leg: False for leg in self.robot.legs}
        c = d.contact
        for i in range(d.ncon):
            g1, g2 = int(c.geom1[i]), int(c.geom2[i])
            if g1 == self.terrain and g2 in self.feet:
                out[self.feet[g2]] = True
            elif g2 == self.terrain and g1 in self.feet:
                out[self.feet[g1]] = True
        return out
