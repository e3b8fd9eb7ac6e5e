# Statically-stable crawl (paper.md section 3).
name: crawl
sequence: [lh, lf, stance, rh, rf, stance]   # W15's lateral sequence (paper: order not published)
velocity: 0.15          # [m/s] forward velocity command (the paper's ~0.11 m/s, rounded up)
swing_duration: 0.45    # [s] nominal swing phase (our choice)
stance_duration: 0.30   # [s] nominal four-leg stance phase (our choice)
step_height: 0.10       # [m] swing apex above the higher end of the step (paper.md section 7)
