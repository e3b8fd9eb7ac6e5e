"""Benchmark: CPU time of MuJoCo's physics per mj_step in a real trial, on the hfield
(sim.terrain_geoms=false) and on the terrain's box geoms (true), twice each (REPS=n for n).

Run with ``OPENBLAS_NUM_THREADS=1 python tests/bench_terrain_geoms.py [overrides]``, e.g.
``sim.max_time=6`` or ``terrain=stairs``. It runs run_trial with the simulator module's
``mujoco`` replaced by a proxy that times (time.process_time: CPU time, not wall) every
mj_step / mj_step1 / mj_step2 call and counts physics steps (mj_step's nstep, plus each
mj_step2: mj_step1 + mj_step2 is one mj_step). No timing is asserted anywhere.
"""

import json
import os
import sys
import time

import mujoco
import numpy as np

import locoplan.sim.mujoco_sim as ms
from locoplan.config import compose_config
from locoplan.experiment.trial import run_trial


class Timed:
    def __init__(self):
        self.cpu = 0.0
        self.steps = 0
        self.ncon = 0

    def __getattr__(self, name):
        return getattr(mujoco, name)

    def mj_step(self, m, d, nstep=1):
        t = time.process_time()
        mujoco.mj_step(m, d, nstep)
        self.cpu += time.process_time() - t
        self.steps += nstep
        self.ncon += d.ncon * nstep

    def mj_step1(self, m, d):
        t = time.process_time()
        mujoco.mj_step1(m, d)
        self.cpu += time.process_time() - t

    def mj_step2(self, m, d):
        t = time.process_time()
        mujoco.mj_step2(m, d)
        self.cpu += time.process_time() - t
        self.steps += 1
        self.ncon += d.ncon


def one(overrides):
    proxy = Timed()
    ms.mujoco = proxy
    try:
        cfg = compose_config(overrides)
        t = time.process_time()
        res = run_trial(cfg)
        total = time.process_time() - t
    finally:
        ms.mujoco = mujoco
    return {"overrides": overrides, "reason": res["reason"], "distance_m": res.get("distance_m"),
            "steps": proxy.steps, "physics_us_per_step": 1e6 * proxy.cpu / proxy.steps,
            "mean_ncon": proxy.ncon / proxy.steps, "trial_cpu_s": total}


if __name__ == "__main__":
    extra = sys.argv[1:]
    out = []
    for rep in range(int(os.environ.get("REPS", "2"))):
        for geoms in ("false", "true"):
            r = one([*extra, f"sim.terrain_geoms={geoms}"])
            r["rep"] = rep
            print(json.dumps(r), flush=True)
            out.append(r)
    for geoms in ("false", "true"):
        us = [r["physics_us_per_step"] for r in out if r["overrides"][-1].endswith(geoms)]
        print(f"terrain_geoms={geoms}: physics {np.mean(us):.1f} us/step (runs: "
              f"{', '.join(f'{u:.1f}' for u in us)})")
