# Experiment: the from-scratch hour (scratch1h_train.yaml, seed 30) with left-right mirrored fitting samples
# (dagger.mirror): from nothing the student is short of data, and the mirror doubles the distinct encounters.
# Paired with scratch1h (same seed, same flights until the students differ):
#   learn-hil train learn_hil/policies/scratchmirror_train.yaml --out /work/train_scratchmirror
base: scratch1h_train.yaml  # this recipe, with the keys below changed
dagger:
  mirror: true
