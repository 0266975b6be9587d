# Experiment: the from-scratch chain with mirrored fitting samples, leg 3: one leg of the shipped recipe with
# dagger.mirror (seed 33, paired with scratchleg3_train.yaml) from scratchmirrorleg2's average
# (scratchmirrorleg2_1d734f6b.pt, recipe scratchmirrorleg2_train.yaml):
#   learn-hil train learn_hil/policies/scratchmirrorleg3_train.yaml --out /work/train_scratchmirrorleg3
# Result (2026-12-14, thirteenth session; 19.1 min with --workers 2 on the idle machine): average.pt (iterations 7-13,
# hash eaba7638, kept as scratchmirrorleg3_eaba7638.pt), 63 min from nothing (25.8 + 18.4 + 19.1). 50 held-out Swap
# Goal trials, sweep seeds 0-3: 0.902 / 0.880 / 0.875 / 0.930, mean 0.897; seeds 4-7: 0.943 / 0.900 / 0.885 / 0.882,
# mean 0.903; all eight 0.900 (57348104: 0.915 on both halves). Level with leg 2 (0.898): the mirrored chain levels
# off about 0.015 below the shipped policy.
base: dropcol_train.yaml  # this recipe, with the keys below changed
seed: 33
init_checkpoint: scratchmirrorleg2_1d734f6b.pt
init_checkpoint_hash: 1d734f6b
dagger:
  mirror: true
