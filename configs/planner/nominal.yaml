# No optimization: nominal durations, CoP shifts chosen in closed form to steer the divergent
# component of motion (DCM) into the next support polygon, footholds at nominal offsets plus the
# step. The "no optimization" baseline.
name: nominal
horizon: 6             # phases planned ahead (one cycle)
stability_margin: 0.1  # [m] r: the CoP keeps this far inside the support polygon (T-RO's 0.1 m)
cop_weight: 0.3      # weight of "CoP near the safe point" against "DCM on target" (our choice)
