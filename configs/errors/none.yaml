# The world is not the map (issue 13): seeded error models between the true world (what MuJoCo
# simulates) and what the planner and controller read. `none`: every model off, the shipped
# scenario is exact. Each block is owned by one module; every value is sweepable like any key.
map: {}        # the height map the planner sees (locoplan/perturb/map.py)
state: {}      # the base state the controller and planner read (locoplan/perturb/world.py)
actuation: {}  # the torques the joints receive (locoplan/perturb/world.py)
world: {}      # pushes on the trunk, friction drawn per trial (locoplan/perturb/world.py)
