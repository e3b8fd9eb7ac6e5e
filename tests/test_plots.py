"""Every figure is drawn by locoplan/plots.py (issue 11): no other module under locoplan/ imports
matplotlib, plots.py imports it only inside the functions that draw (importing the modules that
draw loads no matplotlib), and its one save function writes whole PNGs of the figure's size."""

from __future__ import annotations

import ast
import json
from pathlib import Path

import cv2
import numpy as np
import pytest
from import_probe import modules_loaded_by_importing
from omegaconf import OmegaConf

from locoplan import plots
from locoplan.errors import WriteError
from locoplan.paths import configs_dir
from locoplan.planning.plan_io import plot_plan
from locoplan.terrain import CostMap, HeightMap

PACKAGE = Path(__file__).resolve().parents[1] / "locoplan"


def _matplotlib_imports(tree: ast.AST) -> list[int]:
    """Line numbers of the ``import matplotlib...`` and ``from matplotlib... import`` in
    ``tree`` (at any depth, TYPE_CHECKING blocks included)."""
    lines = []
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            names = [node.module]
        elif isinstance(node, ast.Import):
            names = [a.name for a in node.names]
        else:
            continue
        if any(n == "matplotlib" or n.startswith("matplotlib.") for n in names):
            lines.append(node.lineno)
    return lines


def test_the_scans_see_every_form_of_a_matplotlib_import():
    src = ("import matplotlib\nimport os, matplotlib.pyplot as plt\n"
           "def f():\n    from matplotlib.figure import Figure\n"
           "import matplotlibx\nfrom locoplan import matplotlib_free\n"
           "BLOCKED = ('matplotlib', 'matplotlib.pyplot')\n"
           "if TYPE_CHECKING:\n    from matplotlib.axes import Axes\n"
           "try:\n    import matplotlib.colors\nexcept ImportError:\n    pass\n")
    tree = ast.parse(src)
    assert _matplotlib_imports(tree) == [1, 2, 4, 9, 11]
    assert [n.lineno for n in _run_at_import(tree.body) if _matplotlib_imports(n)] == [1, 2, 11]


def test_plots_is_the_only_module_that_imports_matplotlib():
    paths = sorted(PACKAGE.rglob("*.py"))
    assert len(paths) > 60 and PACKAGE / "plots.py" in paths
    found = {str(p.relative_to(PACKAGE)): lines for p in paths
             if (lines := _matplotlib_imports(ast.parse(p.read_text(encoding="utf-8"))))}
    assert list(found) == ["plots.py"], found


def _run_at_import(body: list[ast.stmt]) -> list[ast.stmt]:
    """The statements of ``body`` that run when the module is imported: not those inside a
    function, nor in an ``if TYPE_CHECKING:`` block."""
    out: list[ast.stmt] = []
    for node in body:
        if isinstance(node, ast.FunctionDef | ast.AsyncFunctionDef):
            continue
        if isinstance(node, ast.If) and ast.unparse(node.test) == "TYPE_CHECKING":
            out += _run_at_import(node.orelse)
        elif isinstance(node, ast.If | ast.For | ast.While | ast.With | ast.Try | ast.ClassDef):
            for block in ("body", "orelse", "finalbody"):
                out += _run_at_import(getattr(node, block, []))
            for handler in getattr(node, "handlers", []):
                out += _run_at_import(handler.body)
        else:
            out.append(node)
    return out


def test_plots_imports_matplotlib_only_inside_functions_and_no_other_locoplan_package():
    tree = ast.parse((PACKAGE / "plots.py").read_text(encoding="utf-8"))
    assert _matplotlib_imports(tree)  # it does draw
    at_import = _run_at_import(tree.body)
    assert at_import and not [n.lineno for n in at_import if _matplotlib_imports(n)]
    mods = {n.module for n in ast.walk(tree) if isinstance(n, ast.ImportFrom) and n.module}
    mods |= {a.name for n in ast.walk(tree) if isinstance(n, ast.Import) for a in n.names}
    assert {m for m in mods if m.split(".")[0] == "locoplan"} == {"locoplan.outdir"}


def test_importing_the_modules_that_draw_loads_no_matplotlib():
    mods = ["locoplan.plots", "locoplan.planning.plan_io", "locoplan.planning.rollout",
            "locoplan.terrain", "locoplan.perturb.map", "locoplan.experiment.pictures",
            "locoplan.experiment.report", "locoplan.experiment.trial"]
    loaded = modules_loaded_by_importing(mods)
    assert set(mods) <= loaded
    assert not {m for m in loaded if m.split(".")[0] == "matplotlib"}


def _size(path: Path) -> tuple[int, int]:
    """(width, height) [px] of the image at ``path``, read by OpenCV (None: not an image)."""
    img = cv2.imread(str(path))
    assert img is not None, f"{path} is no image OpenCV reads"
    return img.shape[1], img.shape[0]


def test_save_png_writes_the_whole_figure_atomically(tmp_path):
    fig = plots.new_figure((3.0, 2.0))
    fig.subplots().plot([0, 1], [0, 1])
    path = tmp_path / "a.png"
    path.write_bytes(b"an older file")
    assert plots.save_png(fig, path, dpi=50) == path
    assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert _size(path) == (150, 100)  # 3 x 2 in at 50 pixels per inch
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a.png"]  # no temporary left
    with pytest.raises(WriteError, match="nowhere"):
        plots.save_png(fig, tmp_path / "nowhere" / "b.png", dpi=50)
    assert not (tmp_path / "nowhere").exists()


def test_plan_png_spans_the_paths_and_footholds_plus_the_margin(tmp_path):
    z = np.zeros((101, 201))  # 4 x 2 m at 2 cm
    cm = CostMap(HeightMap(z=z, resolution=0.02, name="flat"),
                 OmegaConf.load(configs_dir() / "config.yaml").costmap)
    com = [[0.1 * i, 0.5 + 0.1 * i, 1.0] for i in range(11)]  # x 0.5..1.5 m, y 1 m
    rec = {"com": com, "cop": com,
           "footholds": [{"leg": "lf", "x": 2.5, "y": 1.5, "z": 0.0, "t": 1.0},
                         {"leg": "rh", "x": 0.75, "y": 0.75, "z": 0.0, "t": 1.5}]}
    plot_plan(tmp_path / "plan.png", json.loads(json.dumps(rec)), cm, margin=0.5)
    # x 0.5..2.5 and y 0.75..1.5 m grown by 0.5 m: 3.0 x 1.75 m, 2.5 in per m (at least 6 x 3
    # in), 120 pixels per inch
    assert _size(tmp_path / "plan.png") == (900, 525)
