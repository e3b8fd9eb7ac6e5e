"""The report: Wilson interval against hand-computed values, aggregation of a hand-made sweep."""

from __future__ import annotations

import csv
import math

import cv2
import pytest

from locoplan.batch import store
from locoplan.batch.report import trials_frame, wilson_interval
from locoplan.experiment.report import summarize, write_report


def test_wilson_interval_matches_hand_computation():
    # 7 of 10, z = 1.959964, z^2 = 3.841459: centre (0.7 + z^2/20) / (1 + z^2/10) = 0.644493,
    # half-width z sqrt(0.021 + z^2/400) / (1 + z^2/10) = 0.247715 -> (0.396778, 0.892208)
    lo, hi = wilson_interval(7, 10)
    assert lo == pytest.approx(0.396778, abs=2e-6)
    assert hi == pytest.approx(0.892208, abs=2e-6)
    # edge cases in closed form: 0/n -> (0, z^2/(n+z^2)); n/n -> (n/(n+z^2), 1)
    z2 = 1.959963984540054 ** 2
    assert wilson_interval(0, 10) == pytest.approx((0.0, z2 / (10 + z2)))
    assert wilson_interval(10, 10) == pytest.approx((10 / (10 + z2), 1.0))
    assert all(math.isnan(x) for x in wilson_interval(0, 0))


@pytest.mark.slow
def test_wilson_interval_agrees_with_scipy():
    stats = pytest.importorskip("scipy.stats")
    for k, n in ((0, 5), (3, 4), (45, 50), (123, 400)):
        ci = stats.binomtest(k, n).proportion_ci(confidence_level=0.95, method="wilson")
        assert wilson_interval(k, n) == pytest.approx((ci.low, ci.high), abs=1e-9)


def _rec(i, planner, width, success, reason, v=None, status="ok", p50=None, p95=None, rtf=None):
    rec = {"trial_id": f"{i:012x}", "point": {"planner": planner, "terrain.width": width,
                                                "seed": i}, "status": status,
           "success": success, "reason": reason, "mean_velocity_mps": v,
           "planning_ms_p50": p50, "planning_ms_p95": p95, "real_time_factor": rtf}
    if status != "ok":
        rec["error"] = f"{status} happened"
    return rec


def _sweep(tmp_path, records):
    for r in records:
        store.write_record(tmp_path / f"t-{r['trial_id']}", r)
    store.write_sweep_yaml(tmp_path, {"name": "hand", "overrides": [], "seeds": 4,
                                      "grid": {"swept": {"planner": [], "terrain.width": []}}})
    return tmp_path


HAND = [  # coupled at 0.1: 3 of 4 succeed at 0.10, 0.12, 0.14 m/s; one error
    _rec(0, "coupled", 0.1, True, "reached_goal", 0.10, p50=10, p95=30, rtf=0.5),
    _rec(1, "coupled", 0.1, True, "reached_goal", 0.12, p50=20, p95=40, rtf=0.7),
    _rec(2, "coupled", 0.1, True, "reached_goal", 0.14, p50=30, p95=90, rtf=0.9),
    _rec(3, "coupled", 0.1, False, "error", status="error"),
    # decoupled at 0.1: 1 of 4 at 0.06 m/s; fell, stepped_in_gap, killed by --timeout
    _rec(4, "decoupled", 0.1, True, "reached_goal", 0.06, p50=5, p95=6, rtf=2.0),
    _rec(5, "decoupled", 0.1, False, "fell", 0.03, p50=5, p95=6, rtf=2.0),
    _rec(6, "decoupled", 0.1, False, "stepped_in_gap", 0.02, p50=5, p95=6, rtf=2.0),
    _rec(7, "decoupled", 0.1, False, "timeout", status="timeout"),
    # 0.2: only coupled, 0 of 1 (a simulated timeout: the trial's own reason)
    _rec(8, "coupled", 0.2, False, "timeout", 0.01, p50=1, p95=2, rtf=1.0),
]


def test_summary_of_a_hand_made_sweep(tmp_path):
    df, keys = trials_frame(_sweep(tmp_path, HAND))
    assert keys == ["planner", "terrain.width"]
    s = summarize(df, ["terrain.width"]).set_index(["terrain.width", "planner"])
    c, d, c2 = s.loc[(0.1, "coupled")], s.loc[(0.1, "decoupled")], s.loc[(0.2, "coupled")]
    assert (c.trials, c.successes, c.success_rate) == (4, 3, 0.75)
    assert (c.success_ci_low, c.success_ci_high) == pytest.approx(wilson_interval(3, 4))
    assert c.mean_velocity_mps == pytest.approx(0.12)
    assert c.std_velocity_mps == pytest.approx(0.02)  # sample std of 0.10, 0.12, 0.14
    assert (c.n_error, c.n_fell, c.n_wall_timeout) == (1, 0, 0)
    assert (c.planning_ms_p50, c.planning_ms_p95, c.real_time_factor) == (20, 40, 0.7)
    assert d.success_rate == 0.25 and d.mean_velocity_mps == pytest.approx(0.06)
    assert math.isnan(d.std_velocity_mps)  # one success: no spread
    assert (d.n_fell, d.n_stepped_in_gap, d.n_wall_timeout, d.n_timeout) == (1, 1, 1, 0)
    assert (c2.trials, c2.success_rate, c2.n_timeout) == (1, 0.0, 1)
    assert math.isnan(c2.mean_velocity_mps)


@pytest.mark.slow
def test_report_files_and_the_coupled_versus_decoupled_comparison(tmp_path):
    path = write_report(_sweep(tmp_path, HAND))
    with open(tmp_path / "report.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    assert len(rows) == 3
    assert {"success_ci_low", "success_ci_high", "n_crashed", "planning_ms_p95"} <= set(rows[0])
    text = path.read_text()
    assert "## Coupled versus decoupled" in text
    head = next(ln for ln in text.splitlines() if ln.startswith("| terrain.width | success_rate"))
    assert [x.strip() for x in head.strip("|").split("|")] == [  # no columns repeating names
        "terrain.width", "success_rate_coupled", "success_rate_decoupled", "success_points",
        "velocity_cmps_coupled", "velocity_cmps_decoupled", "speed_ratio"]
    comp = text.splitlines()[text.splitlines().index(head) + 2]
    cells = [x.strip() for x in comp.strip("|").split("|")]
    # 75 % vs 25 %: +50 points; 0.12 / 0.06 m/s: ratio 2
    assert cells[0] == "0.1" and cells[3] == "50" and cells[6] == "2"
    png = tmp_path / "plot_terrain.width.png"
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert cv2.imread(str(png)).shape[:2] == (440, 1100)  # 10 x 4 in at 110 pixels per inch
    assert "`00000000000" in text  # the error and timeout trials are listed


@pytest.mark.slow
def test_report_with_a_single_planner_and_no_numeric_key(tmp_path):
    recs = [_rec(i, "coupled", "flat", i % 2 == 0, "reached_goal" if i % 2 == 0 else "fell",
                 0.1, p50=1, p95=2, rtf=1) for i in range(4)]
    path = write_report(_sweep(tmp_path, recs))
    text = path.read_text()
    assert "Coupled versus decoupled" not in text
    assert cv2.imread(str(tmp_path / "plot_planners.png")).shape[:2] == (440, 1100)
    with open(tmp_path / "report.csv", newline="") as f:
        (row,) = list(csv.DictReader(f))
    assert (row["trials"], float(row["success_rate"])) == ("4", 0.5)


def test_the_paper_scoring_reasons_are_counted(tmp_path):
    recs = [_rec(0, "coupled", 0.1, False, "torque_limit", 0.1, p50=1, p95=2, rtf=1),
            _rec(1, "coupled", 0.1, False, "torque_limit", 0.1, p50=1, p95=2, rtf=1),
            _rec(2, "coupled", 0.1, False, "joint_limit", 0.1, p50=1, p95=2, rtf=1),
            _rec(3, "coupled", 0.1, True, "reached_goal", 0.1, p50=1, p95=2, rtf=1),
            _rec(4, "decoupled", 0.1, True, "reached_goal", 0.1, p50=1, p95=2, rtf=1)]
    write_report(_sweep(tmp_path, recs))
    with open(tmp_path / "report.csv", newline="") as f:
        rows = {r["planner"]: r for r in csv.DictReader(f)}
    c, d = rows["coupled"], rows["decoupled"]
    assert (c["n_torque_limit"], c["n_joint_limit"], c["successes"]) == ("2", "1", "1")
    assert (d["n_torque_limit"], d["n_joint_limit"]) == ("0", "0")  # a column even when unseen


def test_the_paper_figures_are_printed_only_beside_the_terrains_the_paper_measured():
    from locoplan.experiment.report import paper_line

    gap = paper_line({"gap"})
    assert "gap 12.76 vs 9.0" in gap and "pallet" not in gap and "ICRA" not in gap
    stones = paper_line({"paper_stones"})
    assert "stepping stones 11.16 vs 6.29" in stones and "90 %" in stones
    assert paper_line({"image"}) is None and paper_line({"flat", "ramp"}) is None
    both = paper_line({"stairs", "gap", "flat"})
    assert "stairs" in both and "gap" in both and "pallet" not in both


def test_a_damaged_trial_json_is_named_not_silently_dropped(tmp_path, capsys):
    """A trial.json that is not JSON, or is {}: the report warns on stderr, names it in
    report.md and counts only the real records (it had reported 'trials: 2' of 3 silently, and
    crashed on {})."""
    sweep = _sweep(tmp_path / "s", HAND)
    (sweep / f"t-{HAND[0]['trial_id']}" / "trial.json").write_text("{not json")
    (sweep / f"t-{HAND[1]['trial_id']}" / "trial.json").write_text("{}")
    md = write_report(sweep, tmp_path / "r").read_text()
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 2 and all(e.startswith("warning: ") and e.endswith("not counted")
                                 for e in err)
    assert "unreadable or not a JSON object" in err[0]
    assert "not a trial record" in err[1]
    assert f"- trials: {len(HAND) - 2} " in md and "2 damaged trial.json not counted" in md


@pytest.mark.parametrize("point", ["x", [1, 2]])
def test_a_trial_json_whose_point_is_not_a_mapping_is_damaged_too(tmp_path, capsys, point):
    """Issue 11's {} again, one field down: a hand-edited point was a traceback (ValueError,
    TypeError) in the report."""
    import json

    sweep = _sweep(tmp_path / "s", HAND)
    path = sweep / f"t-{HAND[0]['trial_id']}" / "trial.json"
    path.write_text(json.dumps({**HAND[0], "point": point}))
    md = write_report(sweep, tmp_path / "r").read_text()
    err = capsys.readouterr().err.strip().splitlines()
    assert err == [f"warning: {path}: not a trial record (its point is a "
                   f"{type(point).__name__}, not a mapping); not counted"]
    assert f"- trials: {len(HAND) - 1} " in md and "1 damaged trial.json not counted" in md
