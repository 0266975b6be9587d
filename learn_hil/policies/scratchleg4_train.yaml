# Experiment: the fourth leg of the from-scratch chain (scratch1h_train.yaml -> scratchleg2_train.yaml ->
# scratchleg3_train.yaml -> this), one leg of dropcol_train.yaml (seed 51) from scratchleg3's average
# (scratchleg3_3bcabc8c.pt: rebuilt on 2026-12-14 with --workers 2 from its recipe, the same hash, 18.5 min on the
# idle 2-core machine; Swap Goal 0.845 / 0.340):
#   learn-hil train learn_hil/policies/scratchleg4_train.yaml --out /work/train_scratchleg4
# Result (2026-12-14, 17.5 min with --workers 2 on the idle machine): average.pt (hash c74e6445), 50 held-out Swap Goal
# trials, sweep seeds 0-3: 0.820 / 0.868 / 0.860 / 0.900, mean 0.862 (its start 0.887): the chain has levelled off at
# the third leg; a fourth leg of the same recipe does not climb further.
base: dropcol_train.yaml  # this recipe, with the keys below changed
seed: 51
init_checkpoint: scratchleg3_3bcabc8c.pt
init_checkpoint_hash: 3bcabc8c
