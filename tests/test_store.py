"""The sweep's files: atomic writes, strict JSON, hashes, the trials.csv layout."""

from __future__ import annotations

import hashlib
import json
import math
import os

import numpy as np
import pytest
import yaml
from omegaconf import OmegaConf

from locoplan.batch import store
from locoplan.experiment.sweep import TRIALS


def test_atomic_write_replaces_whole_file_and_leaves_no_temporary(tmp_path):
    p = tmp_path / "trial.json"
    store.atomic_write_text(p, "old")
    store.atomic_write_text(p, "new")
    assert p.read_text() == "new"
    assert sorted(x.name for x in tmp_path.iterdir()) == ["trial.json"]


def test_atomic_write_interrupted_before_rename_keeps_the_old_file(tmp_path, monkeypatch):
    p = tmp_path / "trials.csv"
    store.atomic_write_text(p, "complete old table")

    def killed(*_):
        raise KeyboardInterrupt

    monkeypatch.setattr(os, "replace", killed)
    with pytest.raises(KeyboardInterrupt):
        store.atomic_write_text(p, "half a new tab")
    assert p.read_text() == "complete old table"
    assert sorted(x.name for x in tmp_path.iterdir()) == ["trials.csv"]


def test_records_are_strict_json():
    rec = {"a": np.float64(1.5), "b": np.int64(3), "c": np.bool_(True), "d": float("nan"),
           "e": [float("inf"), 1.0], "f": np.arange(3), "g": {"h": -math.inf}}
    assert json.loads(store.to_json(rec)) == {"a": 1.5, "b": 3, "c": True, "d": None,
                                              "e": [None, 1.0], "f": [0, 1, 2], "g": {"h": None}}


def test_hash_ignores_key_order_and_depends_on_values_and_seed():
    a = OmegaConf.create({"seed": 1, "terrain": {"width": 0.1, "name": "gap"}})
    b = OmegaConf.create({"terrain": {"name": "gap", "width": 0.1}, "seed": 1})
    c = OmegaConf.create({"seed": 1, "terrain": {"width": 0.15, "name": "gap"}})
    text = "seed: 1\nterrain:\n  name: gap\n  width: 0.1\n\nseed=1\n"
    assert store.config_hash(a, 1) == store.config_hash(b, 1)
    assert store.config_hash(a, 1) == hashlib.sha1(text.encode()).hexdigest()[:12]
    assert store.config_hash(a, 1) != store.config_hash(c, 1)
    assert store.config_hash(a, 1) != store.config_hash(a, 2)


def test_hash_follows_the_contents_of_the_terrain_file(tmp_path):
    f = tmp_path / "map.npy"
    np.save(f, np.zeros((3, 3)))
    cfg = OmegaConf.create({"seed": 0, "terrain": {"name": "image", "path": str(f)}})
    without = hashlib.sha1((yaml.safe_dump(OmegaConf.to_container(cfg), sort_keys=True)
                            + "\nseed=0\n").encode()).hexdigest()[:12]
    keys = TRIALS.file_keys  # locoplan's trial: terrain.path
    assert store.config_hash(cfg, 0) == without  # a file the trial does not name as one
    first = store.config_hash(cfg, 0, file_keys=keys)
    assert first != without  # the file's digest is part of it
    np.save(f, np.ones((3, 3)))  # same path, other heights
    assert store.config_hash(cfg, 0, file_keys=keys) != first
    np.save(f, np.zeros((3, 3)))
    assert store.config_hash(cfg, 0, file_keys=keys) == first


def test_table_puts_swept_keys_first_and_expands_the_point():
    recs = [
        {"trial_id": "b", "point": {"planner": "x", "w": 0.2, "seed": 10}, "status": "ok",
         "success": True, "reason": "reached_goal", "v": 1.0},
        {"trial_id": "a", "point": {"planner": "x", "w": 0.2, "seed": 2}, "status": "error",
         "success": False, "reason": "error", "error": "E: boom"},
    ]
    cols, rows = store.table_rows(recs, ["planner", "w"])
    assert cols == ["planner", "w", "seed", "trial_id", "status", "success", "reason", "v",
                    "error"]
    assert [r["seed"] for r in rows] == [2, 10]  # numeric order, not text order
    assert "point" not in rows[0]


def test_index_finds_trials_by_hash_whatever_their_tag(tmp_path):
    (tmp_path / "old_tag-s0-0123456789ab").mkdir()
    (tmp_path / "not-a-trial").mkdir()
    rec = {"trial_id": "0123456789ab", "success": False, "reason": "fell"}
    store.write_record(tmp_path / "old_tag-s0-0123456789ab", rec)
    assert list(store.index_trials(tmp_path)) == ["0123456789ab"]
    assert store.load_records(tmp_path) == [rec]
