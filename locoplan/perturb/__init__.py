"""Seeded error models between the true world (what MuJoCo simulates) and what the planner and
the controller read (issue 13; configs/errors/*.yaml): ``map`` the height map the planner sees,
``world`` the state, actuation and world errors."""
