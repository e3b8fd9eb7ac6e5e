"""Turns the current planned phase into the controller's Reference, tick by tick.

It keeps each leg's bookkeeping (where a stance foot is, where a swing started), ramps the load
of a foot before lift-off and after touch-down so the contact forces stay continuous, and
interpolates the trunk height between the support planes at the ends of the phase.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from locoplan.control.attitude import (
    AttitudeSpline,
    max_angular_acceleration,
    plane_attitude,
    rotation,
)
from locoplan.control.params import ControllerParams
from locoplan.control.swing import quintic, swing_reference
from locoplan.control.wbc import Reference
from locoplan.planning import support
from locoplan.planning.horizon import CCW, SwingShape, hfe_angle, leg_stretch, swing_shape
from locoplan.planning.plan import Phase


def support_height(feet: dict[str, NDArray], xy: NDArray) -> float:
    """Height [m] at xy of the plane fitted through the given foot contact points."""
    (a, b), c = support.fit_plane(np.array(list(feet.values())))
    return float(a * xy[0] + b * xy[1] + c)


class PhaseExecutor:
    """Per-leg state and the Reference for a phase. Feet positions are foot *centres* [m]."""

    def __init__(self, robot, heightmap, gait, params: ControllerParams,
                 feet_centres: dict[str, NDArray], stability_margin: float = 0.1) -> None:
        """params: the controller's parameters (controller.*, checked)."""
        self.robot = robot
        self.hm = heightmap  # swing clearance and contact normals: the map the robot has
        self.true_map = True  # hm is the terrain itself (no errors.map): exact normals
        self.normal_window = params.normal_window  # [m] perceived maps' normals (set_map)
        self.normal_band = params.normal_band  # [m] ...from the nodes this near the foot's
        self.gait = gait
        self.r = robot.foot_radius
        self.fz_max = params.fz_max
        self.ramp = params.load_ramp
        self.feet = {k: np.asarray(v, float).copy() for k, v in feet_centres.items()}
        self.normals = {k: self._normal(v) for k, v in self.feet.items()}
        self.phase: Phase | None = None
        self.liftoff: NDArray | None = None
        self.target: NDArray | None = None
        self.landed_leg: str | None = None
        self.z0 = self.z1 = 0.0
        self.yaw = 0.0
        self.shift_to: NDArray | None = None  # standing phase: CoM target [m] (quasi-static)
        self.apex = 0.0
        self.s_apex = 0.5  # normalized time of the swing's apex
        # how a swing clears the ground (the planner models the same: horizon.swing_shape)
        self.shape = SwingShape.from_config(
            params, np.array([robot.knee_sign[leg] for leg in CCW]), robot.foot_radius)
        self.touched_at: float | None = None  # early touch-down time of the swing foot [s]
        # Late touch-down: past the phase end a swing foot keeps reaching down this far [m]
        # over this long [s]; step reflex: a foot that hits something early in its swing lifts
        # this much higher [m] and retries (our choices).
        self.reach_down = params.late_reach_down
        self.reach_time = params.late_reach_time
        self.reflex_lift = params.reflex_lift
        self.reflexes = 0
        self.airborne = False
        # A swing foot touching the ground past this fraction of its swing has landed (our
        # choice, controller.early_touchdown); reaching: past the phase's end, still reaching
        # down for a foot not down yet (end_or_reach)
        self.early_frac = params.early_touchdown
        self.reaching = False
        self._swing_t0 = 0.0
        self._swing_T = 1.0
        # Swing HFE guard: the swing reference is lowered (towards the lower of its lift-off and
        # touch-down heights) where it would turn the leg's HFE nearer than this to its stop.
        m = params.swing_hfe_margin
        self.hfe_guard = None if m is None else {
            leg: robot.hfe_limits[leg] + np.array([m, -m]) for leg in robot.legs}
        self._hip_from_com = {leg: robot.hips[leg] - robot.com_offset for leg in robot.legs}
        self.guarded = 0  # control ticks the guard lowered the swing reference
        # Stance reach guard: the trunk's height reference is lowered where it would stretch a
        # foot on the ground further than this from its HFE joint (None: off); it rises back
        # at most this fast [m/s] (a leg lifting off ends its constraint at once).
        self.stance_reach = params.stance_reach
        self.stance_rise = params.stance_rise_rate
        self._drop: float = 0.0
        self._drop_t: float | None = None
        self.lowered = 0  # control ticks the guard lowered the trunk
        # Attitude: follow this fraction of the support plane's roll and pitch, with the
        # flywheel model's acceleration bound for the planner's stability margin.
        self.attitude_follow = params.attitude_follow
        self.acc_max = max_angular_acceleration(robot.inertia, robot.mass, stability_margin)
        self.attitude = AttitudeSpline(0.0, 1.0, np.zeros(2), np.zeros(2), np.zeros(2))

    def set_map(self, heightmap, true_map: bool = False) -> None:
        """Clear the swing's path and take contact normals on this height map from now on (the
        perceived map, errors.map). On a perceived map a normal is the plane fitted over
        ``normal_window`` to the nodes within ``normal_band`` of the foot's height (its own
        surface), as a robot reads its elevation map: one differentiated between two
        cells of a noisy map would tilt by tens of degrees (1 cm noise on 2 cm cells) and turn
        the friction cones, an artefact, not a perception error."""
        self.hm = heightmap
        self.true_map = true_map

    def _normal(self, centre: NDArray) -> NDArray:
        x, y = np.array(centre[0]), np.array(centre[1])
        if self.true_map:
            return self.hm.normal(x, y).reshape(3)
        h = 0.5 * self.normal_window
        g = np.arange(-h, h + 1e-9, min(self.hm.resolution, h))
        gx, gy = np.meshgrid(x + g, y + g)
        z = self.hm.height(gx.ravel(), gy.ravel())
        # the foot's own surface only: not the drop beyond a stone's edge next to it
        same = np.abs(z - float(self.hm.height(x, y))) <= self.normal_band
        A = np.column_stack([gx.ravel() - x, gy.ravel() - y, np.ones(z.size)])[same]
        if len(A) < 3 or np.ptp(A[:, 0]) <= 0 or np.ptp(A[:, 1]) <= 0:
            return np.array([0.0, 0.0, 1.0])
        (a, b, _), *_ = np.linalg.lstsq(A, z[same], rcond=None)
        n = np.array([-a, -b, 1.0])
        return n / np.linalg.norm(n)

    def contact_points(self) -> dict[str, NDArray]:
        return {k: v - np.array([0.0, 0.0, self.r]) for k, v in self.feet.items()}

    @property
    def active(self) -> Phase:
        """The phase being executed (after the first start_phase)."""
        if self.phase is None:
            raise RuntimeError("PhaseExecutor: no phase started yet")
        return self.phase

    def start_phase(self, phase: Phase, landed_leg: str | None) -> None:
        """Begin executing phase (its swing leg lifts now)."""
        self.phase = phase
        self.landed_leg = landed_leg
        leg = phase.swing_leg
        pts = self.contact_points()
        stance_pts = {k: v for k, v in pts.items() if k != leg}
        self.z0 = support_height(pts, phase.com0)
        if leg is not None:
            self.liftoff = self.feet[leg].copy()
            self.target = np.asarray(phase.foothold, float) + np.array([0.0, 0.0, self.r])
            end_pts = dict(stance_pts)
            end_pts[leg] = np.asarray(phase.foothold, float)
            com_end = phase.end()[0]
            self.z1 = support_height(end_pts, com_end)
            self.apex, self.s_apex = self.swing_apex(leg, self.liftoff, self.target)
            self.touched_at = None
            self.airborne = False  # the swing foot has left the ground
            self._swing_t0, self._swing_T = phase.t_start, phase.duration
        else:
            self.liftoff = self.target = None
            self.z1 = support_height(pts, phase.end()[0])
            end_pts = pts
        th0, w0, _ = self.attitude(phase.t_start)
        target = self.attitude_follow * plane_attitude(np.array(list(end_pts.values())), self.yaw)
        self.attitude = AttitudeSpline.plan(
            phase.t_start, phase.duration, th0, w0, target, self.acc_max
        )

    def swing_apex(self, leg: str, p0: NDArray, p1: NDArray) -> tuple[float, float]:
        """Apex height [m] of the foot centre and its normalized time for a swing between the
        foot centres p0 and p1 (horizon.swing_shape: step_height over the highest ground on the
        path, moved and raised where that would not clear an obstacle on it)."""
        lift = np.array([p0[0], p0[1], p0[2] - self.r])
        land = np.array([p1[0], p1[1], p1[2] - self.r])
        apex, s_apex = swing_shape(lift, land, self.hm.dilated(self.r).height,
                                   self.gait.step_height, self.shape.apex_s[CCW.index(leg)],
                                   self.shape, self.hm.noise_std)
        return float(apex) + self.r, float(s_apex)

    def step_reflex(self, t: float, centre: NDArray) -> None:
        """The swing foot hit something early: restart the swing from where it is, higher,
        over the time left (at least a third of the swing)."""
        assert self.phase is not None and self.phase.swing_leg is not None  # only mid-swing
        assert self.target is not None
        self.reflexes += 1
        self.airborne = False
        self.liftoff = np.asarray(centre, float).copy()
        apex, self.s_apex = self.swing_apex(self.phase.swing_leg, self.liftoff, self.target)
        self.apex = max(self.apex, apex) + self.reflex_lift
        left = self.phase.t_end - t
        self._swing_t0, self._swing_T = t, max(left, self.phase.duration / 3)

    def stand(self, phase: Phase, shift_to: NDArray) -> None:
        """Begin the standing phase (no swing): the CoM moves quasi-statically to ``shift_to``
        (2,) [m], the first CoP of the walk."""
        self.start_phase(phase, None)
        self.shift_to = shift_to

    def end_or_reach(self, t: float) -> float | None:
        """At the phase's end (time ``t`` [s]): None if it ends now; for a swing foot not down
        yet, once, the time [s] until which it keeps reaching down instead
        (controller.late_reach_time)."""
        if self.active.swing_leg is not None and self.touched_at is None and not self.reaching:
            self.reaching = True
            return t + self.reach_time
        self.reaching = False
        return None

    def observe_swing(self, t: float, touching: bool, centre: NDArray) -> bool:
        """One control tick's contact of the swing foot: ``touching`` the ground or not, its
        centre ``centre`` [m] as the controller sees it. Off the ground, it has left it; on the
        ground past controller.early_touchdown of its swing, it has landed (True: a stance foot
        from now, :meth:`early_touchdown`); on something before that, after leaving the ground,
        it lifts higher and retries (:meth:`step_reflex`). False but for a landing, and
        always once it has landed or in a phase without a swing."""
        ph = self.active
        if ph.swing_leg is None or self.touched_at is not None:
            return False
        if not touching:
            self.airborne = True
        elif t - ph.t_start > self.early_frac * ph.duration:
            self.early_touchdown(t, centre)
            return True
        elif self.airborne:
            self.step_reflex(t, centre)
        return False

    def early_touchdown(self, t: float, centre: NDArray) -> None:
        """The swing foot touched the ground before the phase end: it becomes a stance foot."""
        assert self.phase is not None and self.phase.swing_leg is not None  # only mid-swing
        leg = self.phase.swing_leg
        self.touchdown(leg, centre)
        self.touched_at = t

    def _hfe(self, leg: str, foot: NDArray, com: NDArray, rot: NDArray) -> float:
        """The leg's HFE angle [rad] with its foot centre at ``foot`` and the trunk at the CoM
        ``com`` with orientation ``rot`` (planar two-link IK in the trunk frame)."""
        r = self.robot
        rel = rot.T @ (foot - (com + rot @ self._hip_from_com[leg]))
        return float(hfe_angle(rel[:2], np.array(rel[2]), r.hfe_offset, r.thigh, r.shank,
                               r.knee_sign[leg]))

    def _guard_hfe(self, leg: str, p: NDArray, v: NDArray, com: NDArray, rot: NDArray
                   ) -> tuple[NDArray, NDArray]:
        """The swing reference lowered, as little as needed (bisection on its height), so that
        the leg's HFE keeps ``controller.swing_hfe_margin`` from its stop; unchanged if it does.
        Lifting a foot that trails far behind its hip (a front leg, knee backward) or leads far
        ahead of it (a hind leg, knee forward) folds the HFE towards its stop; lower, the leg
        is straighter."""
        # Called from reference() only with a guard and during a swing (liftoff/target set).
        assert self.hfe_guard is not None and self.liftoff is not None and self.target is not None
        lo, hi = self.hfe_guard[leg]
        if lo <= self._hfe(leg, p, com, rot) <= hi:
            return p, v
        z_low = min(float(self.liftoff[2]), float(self.target[2]), float(p[2]))
        q = p.copy()
        q[2] = z_low
        if not lo <= self._hfe(leg, q, com, rot) <= hi:
            return p, v  # lowering cannot help: leave the reference as planned
        a, b = z_low, float(p[2])
        for _ in range(10):  # highest height in range, to ~0.1 mm
            q[2] = 0.5 * (a + b)
            a, b = (q[2], b) if lo <= self._hfe(leg, q, com, rot) <= hi else (a, q[2])
        q[2] = a
        self.guarded += 1
        return q, np.array([v[0], v[1], min(float(v[2]), 0.0)])

    def _stretch(self, leg: str, com: NDArray, rot: NDArray) -> float:
        """HFE joint to foot centre [m] of a foot on the ground with the trunk at com, rot."""
        r = self.robot
        rel = rot.T @ (self.feet[leg] - (com + rot @ self._hip_from_com[leg]))
        return float(leg_stretch(rel[:2], np.array(rel[2]), r.hfe_offset))

    def _stance_drop(self, t: float, com: NDArray, rot: NDArray, swinging: str | None) -> float:
        """How far [m] to lower the trunk's height reference at t so that no foot on the
        ground lies further than ``controller.stance_reach`` from its HFE joint (bisection, to
        ~0.1 mm, up to 0.2 m), rising back at most ``stance_rise_rate``: a foot left behind on a
        lower tread, or a trunk raised and pitched by the feet on higher ones, would otherwise
        straighten the knee into its stop. 0 where every leg is within reach."""
        assert self.stance_reach is not None
        legs = [leg for leg in self.robot.legs if leg != swinging]
        lim = self.stance_reach
        need = 0.0
        if max(self._stretch(leg, com, rot) for leg in legs) > lim:
            a, b = 0.0, 0.2
            low = com.copy()
            for _ in range(11):
                low[2] = com[2] - 0.5 * (a + b)
                if max(self._stretch(leg, low, rot) for leg in legs) > lim:
                    a = 0.5 * (a + b)
                else:
                    b = 0.5 * (a + b)
            need = b
        if self._drop_t is not None and need < self._drop:
            need = max(need, self._drop - self.stance_rise * max(t - self._drop_t, 0.0))
        self._drop, self._drop_t = need, t
        if need > 0:
            self.lowered += 1
        return need

    def touchdown(self, leg: str, centre: NDArray) -> None:
        """Record where a swing foot actually landed (its centre) [m]."""
        self.feet[leg] = np.asarray(centre, float).copy()
        self.normals[leg] = self._normal(self.feet[leg])

    def reference(self, t: float, next_swing: str | None) -> Reference:
        ph = self.phase
        assert ph is not None, "reference() before start_phase()"
        tau = t - ph.t_start
        s = 0.0 if ph.duration <= 0 else min(max(tau / ph.duration, 0.0), 1.0)
        b, db, ddb = quintic(s)
        if self.shift_to is not None and ph.index < 0:
            # Standing: move the CoM quasi-statically (a quintic) to the first support.
            delta = self.shift_to - ph.com0
            xy = ph.com0 + delta * b
            vxy = delta * db / max(ph.duration, 1e-3)
            axy = delta * ddb / max(ph.duration, 1e-3) ** 2
        else:
            xy, vxy, axy = ph.com_state(t)
        h = self.robot.com_height
        z = self.z0 + (self.z1 - self.z0) * b + h
        vz = (self.z1 - self.z0) * db / max(ph.duration, 1e-3)
        az = (self.z1 - self.z0) * ddb / max(ph.duration, 1e-3) ** 2
        (roll, pitch), rate, acc = self.attitude(t)
        rot = rotation(roll, pitch, self.yaw)
        swinging = ph.swing_leg if self.touched_at is None else None
        if self.stance_reach is not None:
            drop = self._stance_drop(t, np.array([xy[0], xy[1], z]), rot, swinging)
            z -= drop
        c, sn = np.cos(self.yaw), np.sin(self.yaw)
        omega = np.array([c * rate[0] - sn * rate[1], sn * rate[0] + c * rate[1], 0.0])
        omega_dot = np.array([c * acc[0] - sn * acc[1], sn * acc[0] + c * acc[1], 0.0])
        stance: dict[str, float] = {}
        normals: dict[str, NDArray] = {}
        pos = dict(self.feet)
        vel = {k: np.zeros(3) for k in self.feet}
        for leg in self.robot.legs:
            if leg == swinging:
                continue
            fz = self.fz_max
            if leg == next_swing and ph.t_end - t < self.ramp:
                fz *= max((ph.t_end - t) / self.ramp, 0.02)
            if leg == self.landed_leg and tau < self.ramp:
                fz *= max(tau / self.ramp, 0.02)
            if leg == ph.swing_leg:  # landed early: load it gradually
                assert self.touched_at is not None  # swinging is None only once it touched
                fz *= min(max((t - self.touched_at) / self.ramp, 0.02), 1.0)
            stance[leg] = fz
            normals[leg] = self.normals[leg]
        if swinging is not None:
            assert self.liftoff is not None and self.target is not None  # set by start_phase
            ts = t - self._swing_t0
            p, v, _ = swing_reference(self.liftoff, self.target, self.apex, self._swing_T, ts,
                                      self.s_apex)
            late = ts - self._swing_T
            if late > 0:  # late: keep reaching down, at a bounded depth
                frac = min(late / max(self.reach_time, 1e-3), 1.0)
                p = p - np.array([0.0, 0.0, self.reach_down * frac])
                v = v - np.array([0.0, 0.0, self.reach_down / max(self.reach_time, 1e-3)
                                  if frac < 1 else 0.0])
            if self.hfe_guard is not None:
                p, v = self._guard_hfe(swinging, p, v, np.array([xy[0], xy[1], z]), rot)
            pos[swinging], vel[swinging] = p, v
        return Reference(
            com_pos=np.array([xy[0], xy[1], z]),
            com_vel=np.array([vxy[0], vxy[1], vz]),
            com_acc=np.array([axy[0], axy[1], az]),
            rot=rot,
            omega=omega,
            omega_dot=omega_dot,
            stance=stance,
            normals=normals,
            feet_pos=pos,
            feet_vel=vel,
        )
