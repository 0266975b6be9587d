# Experiment: dart02_train.yaml (one leg of the shipped recipe with DART action noise 0.02 from 57348104, seed 34)
# with seed 38 (a third seed), to tell the recipe's gain from the seed's:
#   learn-hil train learn_hil/policies/dart02s38_train.yaml --out /work/train_dart02s38
# Result (2026-12-13, tenth session; 29 min on one core next to other runs): average.pt (iterations 7-13, hash
# b26e2037) on 50 held-out Swap Goal trials, sweep seeds 0-3: 0.880 / 0.905 / 0.892 / 0.973 (mean 0.912; seed 34's
# c2957358 0.920, 57348104 0.915): the noise's recipe flies like the plain one.
base: dropcol_train.yaml  # this recipe, with the keys below changed
seed: 38
init_checkpoint: dropcol_57348104.pt
init_checkpoint_hash: '57348104'
dagger:
  action_noise: 0.02
  action_noise_hold_s: 0.1
