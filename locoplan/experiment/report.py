"""Turn a sweep of locoplan's trials into report.csv, report.md and PNG plots (the records read
and the generic parts of the report by locoplan/batch/report.py).

One row per grid point (every swept key except ``seed`` and ``planner``) and planner: trials,
success rate with its 95 % Wilson score interval, speed over the successful trials, counts per
failure reason, the median count of replans that chose a plan violating its soft constraints
(infeasible_replans, planning/rollout.py), replanning time, real-time factor. Then coupled
versus decoupled in the paper's terms: the difference in success (percentage points) and the
ratio of mean speeds.
"""

from __future__ import annotations

import math
import re
from pathlib import Path
from typing import Any

import pandas as pd

from locoplan import plots
from locoplan.batch import store
from locoplan.batch.report import (
    head_lines,
    is_numeric,
    md_table,
    median,
    outcome,
    read_sweep,
    unclean_lines,
    wilson_interval,
)
from locoplan.batch.status import WALL_TIMEOUT, Status
from locoplan.experiment.status import TRIAL_REASONS, Reason

# Every unsuccessful outcome gets its column, seen or not: the trial's own reasons (all of
# TRIAL_REASONS but reached_goal, in its order), then the sweep's statuses.
FAILURES = (*(r for r in TRIAL_REASONS if r != Reason.REACHED_GOAL), Reason.ERROR,
            Reason.CRASHED, WALL_TIMEOUT)
# The paper's figures (reference/paper.md section 8): T-RO Table I, simulation, speed [cm/s].
PAPER_SPEEDS_CMPS = (("stepping stones", 11.16, 6.29), ("pallet", 9.23, 6.92),
                     ("stairs", 12.79, 11.26), ("gap", 12.76, 9.00))
# Which of those a terrain generator's sweep is comparable to (others: none is printed).
PAPER_TERRAINS = {"paper_stones": "stepping stones", "stepping_stones": "stepping stones",
                  "pallet": "pallet", "stairs": "stairs", "gap": "gap"}


def paper_line(terrains: set[str]) -> str | None:
    """The paper's coupled-vs-decoupled figures for the terrains a sweep ran on, or None when
    none of them is one the paper measured (an image, flat ground, a ramp)."""
    kinds = {PAPER_TERRAINS[t] for t in terrains if t in PAPER_TERRAINS}
    rows = [(t, c, d) for t, c, d in PAPER_SPEEDS_CMPS if t in kinds]
    if not rows:
        return None
    text = "; ".join(f"{t} {c} vs {d} (ratio {c / d:.2f})" for t, c, d in rows)
    line = f"Paper (T-RO Table I, simulation, cm/s, coupled vs decoupled): {text}."
    if "stepping stones" in kinds:
        line += " ICRA 2017: stepping stones 90 % vs W15's 60 % (+30 points)."
    return line


def sweep_terrains(meta: dict, df) -> set[str]:
    """Terrain generator names of a sweep: the swept ``terrain`` column, else the base config's."""
    if "terrain" in df.columns:
        return {str(t) for t in df["terrain"].dropna().unique()}
    name = ((meta.get("base_config") or {}).get("terrain") or {}).get("name")
    return {str(name)} if name else set()


def summarize(df: pd.DataFrame, grid_keys: list[str]) -> pd.DataFrame:
    """One row per grid point and planner (see the module docstring for the columns)."""
    df = df.copy()
    df["planner"] = df["planner"].fillna("-") if "planner" in df else "-"
    df["_outcome"] = df.apply(outcome, axis=1)
    df["_success"] = df["success"].map(lambda v: v is True or v == "True" or v == 1)
    by = [*grid_keys, "planner"]
    seen = [o for o in df.loc[~df["_success"], "_outcome"].unique() if o not in FAILURES]
    rows = []
    for key, g in df.groupby(by, sort=True, dropna=False):
        key = key if isinstance(key, tuple) else (key,)
        n, k = len(g), int(g["_success"].sum())
        lo, hi = wilson_interval(k, n)
        v = pd.to_numeric(g.loc[g["_success"], "mean_velocity_mps"]
                          if "mean_velocity_mps" in g else pd.Series(dtype=float),
                          errors="coerce").dropna()
        ok = g[g["status"] == Status.OK] if "status" in g else g
        row: dict[str, Any] = dict(zip(by, key, strict=True))
        row |= {"trials": n, "successes": k, "success_rate": k / n,
                "success_ci_low": lo, "success_ci_high": hi,
                "mean_velocity_mps": float(v.mean()) if len(v) else math.nan,
                "std_velocity_mps": float(v.std(ddof=1)) if len(v) > 1 else math.nan}
        fails = g.loc[~g["_success"], "_outcome"].value_counts()
        row |= {f"n_{o}": int(fails.get(o, 0)) for o in (*FAILURES, *seen)}
        # infeasible_replans: its median over the trials (a sweep before it was recorded: nan)
        for col in ("infeasible_replans", "planning_ms_p50", "planning_ms_p95",
                    "real_time_factor"):
            row[col] = median(ok[col]) if col in ok else math.nan
        rows.append(row)
    return pd.DataFrame(rows)


def _pick_pair(planners: list[str]) -> tuple[str, str] | None:
    """The (coupled, decoupled) planners to compare: 'coupled' and 'decoupled' themselves when
    both ran (an ablation sweep runs variants of each), else the only one of each kind."""
    if "coupled" in planners and "decoupled" in planners:
        return "coupled", "decoupled"
    dec = [p for p in planners if "decoupled" in p]
    cou = [p for p in planners if "coupled" in p and "decoupled" not in p]
    return (cou[0], dec[0]) if len(dec) == 1 and len(cou) == 1 else None


def compare(summary: pd.DataFrame, grid_keys: list[str]) -> pd.DataFrame:
    """Coupled vs decoupled per grid point: success points (difference in percentage points of
    success rate) and speed ratio (coupled / decoupled mean speed of successful trials)."""
    pair = _pick_pair(sorted(summary["planner"].astype(str).unique()))
    if pair is None:
        return pd.DataFrame()
    c, d = (summary[summary["planner"] == p].assign(_all=0) for p in pair)
    j = c.merge(d, on=[*grid_keys, "_all"], how="inner", suffixes=("_c", "_d"))
    out = pd.DataFrame({
        **{k: j[k] for k in grid_keys},
        "success_rate_coupled": j["success_rate_c"], "success_rate_decoupled": j["success_rate_d"],
        "success_points": 100.0 * (j["success_rate_c"] - j["success_rate_d"]),
        "velocity_cmps_coupled": 100.0 * j["mean_velocity_mps_c"],
        "velocity_cmps_decoupled": 100.0 * j["mean_velocity_mps_d"],
        "speed_ratio": j["mean_velocity_mps_c"] / j["mean_velocity_mps_d"],
    })
    out.attrs["pair"] = pair  # the planner names compared (the table's columns do not repeat them)
    return out


def _series(g: pd.DataFrame, label: str, key: str | None) -> plots.SweepSeries:
    """One planner's (and other keys' values') line of a plot against ``key`` (None: a bar)."""
    if key is not None:
        g = g.assign(_x=pd.to_numeric(g[key])).sort_values("_x")
    # clip: at a rate of 0 or 1 rounding can put the Wilson bound a hair past the rate
    return plots.SweepSeries(
        label=label, x=[label] if key is None else list(g["_x"]),
        rate=list(g["success_rate"]),
        rate_below=list((g["success_rate"] - g["success_ci_low"]).clip(lower=0)),
        rate_above=list((g["success_ci_high"] - g["success_rate"]).clip(lower=0)),
        successes=[int(k) for k in g["successes"]], trials=[int(n) for n in g["trials"]],
        speed=list(100 * g["mean_velocity_mps"]), speed_std=list(100 * g["std_velocity_mps"]))


def plot(summary: pd.DataFrame, grid_keys: list[str], out: Path) -> list[Path]:
    """PNGs of success rate (with Wilson interval) and speed against each numeric swept key,
    one line per planner (and per value of the other swept keys); bars when none is numeric
    (drawn by locoplan/plots.py)."""
    paths = []
    numeric: list[str | None] = [k for k in grid_keys if is_numeric(summary, k)]
    for key in numeric or [None]:
        others = [k for k in grid_keys if k != key]
        series = []
        for label, g in summary.groupby([*others, "planner"], dropna=False, sort=True):
            label = " ".join(map(str, label if isinstance(label, tuple) else (label,)))
            series.append(_series(g, label, key))
        name = re.sub(r"[^A-Za-z0-9_.]+", "_", key) if key else "planners"
        paths.append(plots.save_png(plots.sweep_figure(key, series), out / f"plot_{name}.png",
                                    dpi=plots.SWEEP_DPI))
    return paths


def write_report(sweep_dir: Path, out: Path | None = None) -> Path:
    """Write report.csv, report.md and plot_*.png for the sweep in ``sweep_dir``; returns
    report.md's path. Raises SweepError when the folder holds no finished trial."""
    t = read_sweep(sweep_dir, out)
    df, out = t.df, t.out
    grid_keys = [k for k in t.keys if k != "planner"]
    summary = summarize(df, grid_keys)
    store.atomic_write_text(out / "report.csv", summary.to_csv(index=False))
    comp = compare(summary, grid_keys)
    plots = plot(summary, grid_keys, out)
    lines = [*head_lines(t),
             "## Results per grid point and planner", "",
             ("Success rate over all trials (error, crashed and timeout count as failures); "
              "speed over successful trials."), "", md_table(summary), ""]
    if not comp.empty:
        paper = paper_line(sweep_terrains(t.meta, df))
        c, d = comp.attrs["pair"]
        names = "" if (c, d) == ("coupled", "decoupled") else f" (coupled: `{c}`, decoupled: `{d}`)"
        lines += ["## Coupled versus decoupled", "",
                  (f"success_points: coupled minus decoupled success rate [percentage points]; "
                   f"speed_ratio: coupled / decoupled mean speed of successful trials{names}."),
                  "",
                  md_table(comp), ""]
        if paper:
            lines += [paper, ""]
    lines += unclean_lines(df)
    lines += ["## Plots", "", *(f"![{p.stem}]({p.name})" for p in plots), ""]
    path = out / "report.md"
    store.atomic_write_text(path, "\n".join(lines))
    return path
