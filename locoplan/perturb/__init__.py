"""Error models between the true world (what MuJoCo simulates) and what the planner and the
controller read (issue 13; configs/errors/*.yaml): ``world`` holds the state, actuation and
world errors."""
