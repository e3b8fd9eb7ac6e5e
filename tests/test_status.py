"""Reasons and statuses are one definition each (a trial's reasons: experiment/status.py; an
attempt's statuses: batch/status.py) and, being StrEnums, reach every file as the plain strings
the files always held."""

from __future__ import annotations

import csv
import io
import json

import yaml

from locoplan.batch import store
from locoplan.batch.status import Status
from locoplan.experiment.report import FAILURES
from locoplan.experiment.status import TRIAL_REASONS, Reason


def test_members_are_their_strings_in_every_output():
    rec = {"status": Status.OK, "reason": Reason.STEPPED_IN_GAP}
    assert json.loads(json.dumps(rec)) == {"status": "ok", "reason": "stepped_in_gap"}
    assert f"{Reason.FELL}: {Status.CRASHED:<8}|" == "fell: crashed |"
    buf = io.StringIO()
    csv.writer(buf).writerow(rec.values())
    assert buf.getvalue().strip() == "ok,stepped_in_gap"
    # jsonable hands YAML plain strings (safe_dump refuses a str subclass)
    assert yaml.safe_dump(store.jsonable(rec)) == "reason: stepped_in_gap\nstatus: ok\n"
    assert Reason.FELL == "fell" and {"fell": 1}[Reason.FELL] == 1  # records read from disk


def test_report_columns_follow_the_reasons():
    assert [str(r) for r in TRIAL_REASONS] == ["reached_goal", "fell", "stepped_in_gap",
                                              "torque_limit", "joint_limit", "timeout",
                                              "diverged"]
    assert [str(f) for f in FAILURES] == ["fell", "stepped_in_gap", "torque_limit", "joint_limit",
                                         "timeout", "diverged", "error", "crashed", "wall_timeout"]
