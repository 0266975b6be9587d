# Experiment: dart02_train.yaml (one leg of the shipped recipe with DART action noise 0.02 from 57348104, seed 34)
# with seed 35, to tell the recipe's gain from the seed's:
#   learn-hil train learn_hil/policies/dart02s35_train.yaml --out /work/train_dart02s35
# Result (2026-12-13, tenth session; 33 min on one core next to three other runs): average.pt (iterations 7-13, hash
# 5e9f5967) on 50 held-out Swap Goal trials 0.873 / 0.540 (seed 34: 0.932 / 0.660): inside the spread of plain legs.
base: dropcol_train.yaml  # this recipe, with the keys below changed
seed: 35
init_checkpoint: dropcol_57348104.pt
init_checkpoint_hash: '57348104'
dagger:
  action_noise: 0.02
  action_noise_hold_s: 0.1
