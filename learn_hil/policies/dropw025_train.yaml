# Experiment: the shipped recipe (dropcol_train.yaml, same warm start 1b468d4a and seed 25) with a 0.25 s collision
# window instead of 0.5 s (dagger.drop_after_collision_s), to see how the window's length matters:
#   learn-hil train learn_hil/policies/dropw025_train.yaml --out /work/train_dropw025
# Result (2026-12-13, eighth session, 27 min on one core, two runs sharing the 2 cores): average.pt (iterations 7-13,
# hash 65e04ae2) on 50 held-out Swap Goal trials 0.845 / 0.440 (quad-quad 0.100, obstacle 0.105); the 0.5 s window of the same seed
# and start: 0.905 / 0.580. Not monotone in the window: the three runs differ as much as seeds do; not shipped.
base: dropcol_train.yaml  # this recipe, with the keys below changed
dagger:
  drop_after_collision_s: 0.25
