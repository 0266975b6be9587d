# Experiment: the shipped recipe (default_train.yaml, same warm start 1b468d4a and seed 25) with a 0.25 s collision
# window instead of 0.5 s (dagger.drop_after_collision_s), to see how the window's length matters:
#   learn-hil train learn_hil/policies/dropw025_train.yaml --out /work/train_dropw025
base: default_train.yaml  # this recipe, with the keys below changed
dagger:
  drop_after_collision_s: 0.25
