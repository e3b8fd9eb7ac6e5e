"""The batch engine: expand a grid of Hydra overrides, run every (point, seed) as a trial in
its own process (a fork server locally, or Ray), record each trial as it ends, resume, and read
the records back into tables.

It knows nothing of robots: what a trial is (its function, the modules its worker preloads,
the config keys naming its input files, the fields its records carry) is handed to it as a
:class:`~locoplan.batch.sweep.TrialRunner`; locoplan's own trial is wired in by
``locoplan/experiment/sweep.py``. Nothing here imports robot, planning, control, sim, terrain,
perturb, scenario or experiment (checked in ``tests/test_batch_boundary.py``).
"""
