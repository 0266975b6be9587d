# Experiment: a leg of the radio-view recipe from the shipped default.pt (1b468d4a) with twice the worlds per
# iteration (32 x 2 batches), the recent window doubled to match (1.8 M samples, reservoir 400 k) and 6 fitting
# epochs instead of 10 (about the same number of gradient steps per iteration), seed 23:
#   learn-hil train learn_hil/policies/worlds32_train.yaml --out /work/train_worlds32
# Result (2026-12-13, eighth session, 43 min on one core next to two other runs): average.pt (iterations 7-13, hash
# db25e8d7) on 50 held-out Swap Goal trials 0.850 / 0.440 (its warm start 1b468d4a: 0.890 / 0.520); not shipped.
base: rvleg_train.yaml  # this recipe, with the keys below changed
seed: 23
init_checkpoint: rvleg2s20_1b468d4a.pt
init_checkpoint_hash: 1b468d4a
dagger:
  worlds: 32
  max_samples: 1800000
  reservoir_samples: 400000
  epochs: 6
