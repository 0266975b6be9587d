# Experiment: the opposite of dropinf_train.yaml. Leaving out the samples labelled by an infeasible expert QP made the
# student worse (Swap Goal 0.820 / 0.828 on sweep seed 0 over two seeds, its obstacle contacts up from 7.5-10 % to
# 14.5 %): those labels, the hardest to fit, are where it learns to push off an obstacle with a neighbor beside it.
# So here they count three times (dagger.infeasible_repeat: stored three times). One leg from 57348104, seed 43:
#   learn-hil train learn_hil/policies/infrep3_train.yaml --out /work/train_infrep3
# Result (2026-12-14, 25 min on one core next to the other): average.pt (hash 1c837ad1), 50 held-out Swap Goal
# trials, sweep seeds 0-3: 0.930 / 0.890 / 0.882 / 0.953, mean 0.914 (57348104: 0.915); overall
# 0.740 / 0.560 / 0.540 / 0.800, mean 0.660 (0.610): level on quad success.
base: dropcol_train.yaml  # this recipe, with the keys below changed
seed: 43
init_checkpoint: dropcol_57348104.pt
init_checkpoint_hash: '57348104'
dagger:
  infeasible_repeat: 3
