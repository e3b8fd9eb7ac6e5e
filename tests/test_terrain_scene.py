"""The MuJoCo hfield is the HeightMap: rays cast down agree to 1 mm; a dropped ball rests on it."""

import mujoco
import numpy as np
import pytest
from omegaconf import OmegaConf

from locoplan.paths import configs_dir
from locoplan.terrain import HeightMap, add_terrain, build_heightmap


def built(name, **over):
    c = OmegaConf.merge(OmegaConf.load(configs_dir() / "terrain" / f"{name}.yaml"), over)
    return build_heightmap(c, np.random.default_rng(4))


def smooth_random(rng):
    """Gently curved random ground: cells are nearly planar, so triangles ~= bilinear."""
    ys, xs = np.mgrid[0:81, 0:121] * 0.02
    z = sum(a * np.sin(kx * xs + ky * ys + ph) for a, kx, ky, ph in
            rng.uniform([0.01, -3, -3, 0], [0.05, 3, 3, 6], size=(4, 4)))
    return HeightMap(z=z, resolution=0.02, origin=(-0.7, -0.9), start=(0.0, 0.0), goal_x=1.0)


def ray_heights(hm, x, y, **kw):
    spec = mujoco.MjSpec()
    add_terrain(spec, hm, **kw)
    m = spec.compile()
    d = mujoco.MjData(m)
    mujoco.mj_forward(m, d)
    top = float(hm.z.max()) + 1.0
    gid = np.zeros(1, np.int32)
    out = []
    for xi, yi in zip(x, y, strict=True):
        dist = mujoco.mj_ray(m, d, np.array([xi, yi, top]), np.array([0.0, 0.0, -1.0]), None, 1,
                             -1, gid)
        assert gid[0] == 0, "the ray hits the terrain geom"
        out.append(top - dist)
    return m, np.array(out)


def planar_points(hm, rng, n=300):
    """Random points at least two cells from the map border, in cells where MuJoCo's two
    triangles and the bilinear patch coincide (z00 + z11 == z10 + z01)."""
    r = hm.resolution
    x = rng.uniform(hm.x_min + 2 * r, hm.x_max - 2 * r, size=4 * n)
    y = rng.uniform(hm.y_min + 2 * r, hm.y_max - 2 * r, size=4 * n)
    ix = ((x - hm.x_min) // r).astype(int)
    iy = ((y - hm.y_min) // r).astype(int)
    z = hm.z
    twist = z[iy, ix] + z[iy + 1, ix + 1] - z[iy, ix + 1] - z[iy + 1, ix]
    keep = np.abs(twist) < 1e-9
    return x[keep][:n], y[keep][:n]


@pytest.mark.parametrize("name,over", [("stepping_stones", {}), ("stairs", {}), ("ramp", {}),
                                       ("gap", {"far_side": 0.06}), ("flat", {})])
def test_rays_match_heightmap_to_a_millimetre(name, over):
    hm = built(name, **over)
    x, y = planar_points(hm, np.random.default_rng(0))
    assert len(x) >= 100
    _, z = ray_heights(hm, x, y)
    np.testing.assert_allclose(z, hm.height(x, y), atol=1e-3)


def test_rays_on_smooth_random_ground():
    rng = np.random.default_rng(1)
    hm = smooth_random(rng)
    r = hm.resolution
    x = rng.uniform(hm.x_min + 2 * r, hm.x_max - 2 * r, 200)
    y = rng.uniform(hm.y_min + 2 * r, hm.y_max - 2 * r, 200)
    _, z = ray_heights(hm, x, y)
    np.testing.assert_allclose(z, hm.height(x, y), atol=1e-3)
    # at grid nodes triangles and bilinear agree exactly
    nodes_x, nodes_y = hm.xs()[5:-5:7], hm.ys()[5:-5:7]
    gx, gy = np.meshgrid(nodes_x, nodes_y)
    _, zn = ray_heights(hm, gx.ravel(), gy.ravel())
    np.testing.assert_allclose(zn, hm.z[5:-5:7, 5:-5:7].ravel(), atol=1e-5)


def test_geom_collision_flags_friction_and_a_resting_ball():
    hm = built("stairs")
    spec = mujoco.MjSpec()
    add_terrain(spec, hm, friction=0.7)
    body = spec.worldbody.add_body(pos=[1.0, 0.2, 0.6])  # first tread (0.8-1.28 m), z 0.14
    body.add_freejoint()
    body.add_geom(type=mujoco.mjtGeom.mjGEOM_SPHERE, size=[0.05, 0, 0], contype=0,
                  conaffinity=1, mass=1.0)
    m = spec.compile()
    g = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, "terrain")
    assert (m.geom_contype[g], m.geom_conaffinity[g]) == (1, 0)
    assert m.geom_friction[g][0] == pytest.approx(0.7)
    d = mujoco.MjData(m)
    for _ in range(1500):
        mujoco.mj_step(m, d)
    assert d.qpos[2] == pytest.approx(0.14 + 0.05, abs=3e-3)
