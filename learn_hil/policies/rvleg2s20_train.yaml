# The recipe of 1b468d4a (rvleg2s20_1b468d4a.pt; named default_train.yaml while it was the shipped default, until
# 2026-12-13, eighth session): the second leg of the radio-view expert, the chain gm1leg3_train.yaml (c25874de) ->
# rvleg_train.yaml (rvleg_e38a206b.pt) -> this file (see default_eval.md):
#   learn-hil train learn_hil/policies/rvleg2s20_train.yaml --out /work/train_rvleg2s20
# The c25874de recipe (gm1leg3_train.yaml: class-K gain 1.0, 8 cm obstacle margin, pull capped at 1 m) with an expert
# whose neighbors are the drone's radio table, as the student's observation holds them (expert.radio_view_only),
# warm-started from the first such leg, seed 20. The weights of iterations 7-13 are averaged into average.pt.
# 14 iterations, 25 min on one core (two runs sharing the 2 cores). 50 held-out trials: Swap Goal
# 0.890 / 0.520 (sweep seeds 1 and 2: 0.900 / 0.580, 0.870 / 0.460), Straight Line 0.998 / 0.980, hover 0.020-0.023 m.
# The same leg with seed 19 (rvleg2_train.yaml): Swap Goal 0.880 / seed 1 0.920; a third leg (rvleg3s21, rvleg3s22):
# no better.
base: rvleg_train.yaml  # this recipe, with the keys below changed
seed: 20
init_checkpoint: rvleg_e38a206b.pt
init_checkpoint_hash: e38a206b
