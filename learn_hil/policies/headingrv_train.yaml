# Experiment: the shipped recipe (default_train.yaml) from the shipped policy 1b468d4a on every heading
# (scenarios.random_heading: each training world rotated about z), seed 23, so that the multi-heading swap missions
# could fly the policy by default:
#   learn-hil train learn_hil/policies/headingrv_train.yaml --out /work/train_headingrv
# Result (2026-12-13, 29 min on one core): average.pt (iterations 7-13, hash 8dc8c6ca): bilateral swap (30 trials)
# 0.233, +x Swap Goal (50 held-out trials) 0.487 (1b468d4a: 0.325 and 0.890): a warm-started leg on every heading
# loses the +x benchmark and does not win the swap missions; not shipped.
base: rvleg2s20_train.yaml  # this recipe, with the keys below changed
seed: 23
init_checkpoint: rvleg2s20_1b468d4a.pt
init_checkpoint_hash: 1b468d4a
scenarios:
  random_heading: true  # every heading: the swap missions fly -x, +-y and diagonals too
