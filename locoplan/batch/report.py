"""A sweep's records as a table, and what any report of them needs: the Wilson score interval
of a success rate, each record's outcome, markdown tables, the report's head (sweep, commit,
counts) and its list of trials that did not finish cleanly. What a report says of the trials
themselves (per planner, speeds, the paper's figures) is the trial's: locoplan's is
locoplan/experiment/report.py.
"""

from __future__ import annotations

import math
import sys
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import pandas as pd

from locoplan.batch import store
from locoplan.batch.status import WALL_TIMEOUT, Status
from locoplan.batch.store import SweepError
from locoplan.outdir import check_out_dir, make_dirs

Z95 = 1.959963984540054  # two-sided 95 % standard normal quantile


def wilson_interval(successes: int, trials: int, z: float = Z95) -> tuple[float, float]:
    """Wilson score interval of a binomial proportion: (low, high) in [0, 1]; NaNs for 0 trials."""
    if trials <= 0:
        return math.nan, math.nan
    p = successes / trials
    denom = 1.0 + z * z / trials
    centre = (p + z * z / (2 * trials)) / denom
    half = z * math.sqrt(p * (1 - p) / trials + z * z / (4 * trials * trials)) / denom
    return max(0.0, centre - half), min(1.0, centre + half)


def trials_frame(sweep_dir: Path, damaged: list[tuple[Path, str]] | None = None
                 ) -> tuple[pd.DataFrame, list[str]]:
    """All finished trials of a sweep (one row each, as in trials.csv) and the swept keys; a
    damaged trial.json is not counted and, with ``damaged`` given, listed there."""
    records = store.load_records(sweep_dir, damaged)
    if not records:
        raise SweepError(str(sweep_dir), "holds no finished trials (no */trial.json)")
    swept = list((store.read_sweep_yaml(sweep_dir).get("grid") or {}).get("swept") or {})
    columns, rows = store.table_rows(records, swept)
    df = pd.DataFrame(rows, columns=columns)
    keys = columns[: columns.index("seed")]
    return df, keys


def outcome(row: pd.Series) -> str:
    """A record's outcome: its trial's reason when the attempt ended ok, else its status
    (:data:`WALL_TIMEOUT` for one killed past ``--timeout``)."""
    status = row.get("status", Status.OK)
    if status == Status.OK or pd.isna(status):
        return str(row.get("reason"))
    return WALL_TIMEOUT if status == Status.TIMEOUT else str(status)


def median(s: pd.Series) -> float:
    """The median of the numbers in ``s`` (others ignored); NaN when there is none."""
    s = pd.to_numeric(s, errors="coerce").dropna()
    return float(s.median()) if len(s) else math.nan


def is_numeric(df: pd.DataFrame, key: str) -> bool:
    """Whether column ``key`` holds numbers only (and at least one)."""
    vals = df[key].dropna()
    return len(vals) > 0 and pd.to_numeric(vals, errors="coerce").notna().all()


def _fmt(v: Any) -> str:
    if isinstance(v, float):
        return "-" if math.isnan(v) else f"{v:.3g}"
    return str(v)


def md_table(df: pd.DataFrame) -> str:
    """A GitHub-flavoured markdown table of ``df`` (floats to 3 significant digits)."""
    head = "| " + " | ".join(map(str, df.columns)) + " |"
    rule = "|" + "|".join("---" for _ in df.columns) + "|"
    body = ["| " + " | ".join(_fmt(v) for v in row) + " |" for row in df.itertuples(index=False)]
    return "\n".join([head, rule, *body])


@dataclass(frozen=True)
class SweepTable:
    """A sweep read for its report: the records (``df``), the swept keys, the damaged
    trial.json files not counted, sweep.yaml, and the folder the report goes into."""

    sweep_dir: Path
    out: Path
    df: pd.DataFrame
    keys: list[str]
    damaged: list[tuple[Path, str]]
    meta: dict[str, Any]


def read_sweep(sweep_dir: Path, out: Path | None = None) -> SweepTable:
    """Read the sweep in ``sweep_dir`` for a report into ``out`` (default: ``sweep_dir``): the
    folders checked, the records read (a warning on stderr for each damaged trial.json, never a
    silent undercount), then ``out`` made. Raises SweepError when the folder holds no finished
    trial, a LocoplanError when ``out`` cannot be a folder."""
    sweep_dir = Path(sweep_dir)
    if not sweep_dir.is_dir():
        raise SweepError(str(sweep_dir), "no such sweep folder")
    what = f"--out '{out}'" if out is not None else str(sweep_dir)
    out = Path(out) if out is not None else sweep_dir
    check_out_dir(out, what)
    damaged: list[tuple[Path, str]] = []
    df, keys = trials_frame(sweep_dir, damaged)
    for path, why in damaged:
        print(f"warning: {path}: {why}; not counted", file=sys.stderr)
    make_dirs(out, what)
    return SweepTable(sweep_dir, out, df, keys, damaged, store.read_sweep_yaml(sweep_dir))


def head_lines(t: SweepTable) -> list[str]:
    """The report's title and its lines of overrides, seeds, commit and trial counts."""
    git = t.meta.get("git") or {}
    status = t.df["status"].value_counts().to_dict() if "status" in t.df else {}
    overrides = " ".join(t.meta.get("overrides", [])) or "-"
    dirty = " (dirty)" if git.get("dirty") else ""
    counts = ", ".join(f"{v} {k}" for k, v in status.items())
    return [f"# Sweep report: {t.meta.get('name', t.sweep_dir.name)}", "",
            f"- overrides: `{overrides}`, seeds 0..{int(t.meta.get('seeds', 1)) - 1}",
            f"- commit: `{git.get('commit')}`{dirty}; started {t.meta.get('started', '-')}",
            f"- trials: {len(t.df)} ({counts})"
            + (f"; {len(t.damaged)} damaged trial.json not counted: "
               + ", ".join(f"`{p.parent.name}`" for p, _ in t.damaged) if t.damaged else ""), ""]


def unclean_lines(df: pd.DataFrame, most: int = 50) -> list[str]:
    """The report's section listing (up to ``most``) trials whose status is not ok; [] if none."""
    bad = df[df["status"] != Status.OK] if "status" in df else df.iloc[:0]
    if not len(bad):
        return []
    return ["## Trials that did not finish cleanly", "",
            *(f"- `{r.trial_id}` {r.status}: {r.error}" for r in bad.head(most).itertuples()), ""]
