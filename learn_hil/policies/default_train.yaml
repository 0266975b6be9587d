# The recipe of the previous default 80809408 (scratchchain_80809408.pt, shipped 2026-12-20 to 2026-12-21; the
# shipped default.pt is carryfullleg6_train.yaml, this recipe from aab2d91e): the fifth leg of the from-scratch
# mirrored chain (scratchchain_train.yaml: scratchmirror_train.yaml -> scratchmirrorleg2_train.yaml ->
# scratchsoftleg3_train.yaml -> scratchsoftleg4_train.yaml -> this file), the fourth leg's recipe once more from its
# average 064b13d5 (scratchsoftleg4_064b13d5.pt) with a new seed (named scratchsoftleg5_train.yaml until it shipped,
# 2026-12-20, seventeenth session):
#   learn-hil train learn_hil/policies/default_train.yaml --out /work/train_default
# Seed 56; the weights of iterations 7-13 are averaged into average.pt -> default.pt. 14 iterations, 94 min on one
# core beside evaluations and a CI run on the sixteenth session's slow machine (about 21 min expected on the
# thirteenth's).
# 50 held-out Swap Goal trials, sweep seeds 0-7: 0.922 / 0.902 / 0.935 / 0.965 / 0.973 / 0.938 / 0.927 / 0.917,
# mean 0.935 (064b13d5: 0.919, paired +0.016, standard error 0.008); unused sweep seeds 8-15: 0.932 / 0.940 / 0.955 /
# 0.930 / 0.905 / 0.907 / 0.890 / 0.945, mean 0.926 (064b13d5: 0.920, paired +0.006, standard error 0.007, level
# there). The SBC on seeds 0-15: 0.971, so 0.041 from it (paired,
# standard error 0.006; 0.042 on seeds 0-7, 0.041 on 8-15). Straight Line sweep seeds 0 / 1: 1.000 / 1.000 both.
# Hover (hover.yaml, max error over the last 3 s, seeds 0 / 1): 0.015 / 0.015 m. Comm sweep 50-5 Hz: 1.000 / 1.000
# at every rate. Gap test: 1.00 at every gap, 0.6 to 0.2 m.
# Rebuilt with the current code (the C QP, the fit on two threads) on the nineteenth session's machine: 27.9 min
# with --workers 2, average 3ea4d7f4, Swap Goal 0.919 on sweep seeds 0-7 and 0.919 on 8-15 (paired with 80809408
# -0.011, standard error 0.004, over the 16): another draw of this recipe, at 064b13d5's level (default_eval.md).
# The weights are bit for bit the same on one machine with one code, not across CPUs.
base: scratchsoftleg4_train.yaml  # this recipe, with the keys below changed
seed: 56
init_checkpoint: scratchsoftleg4_064b13d5.pt
init_checkpoint_hash: 064b13d5
