# Experiment: the opposite of dropinf_train.yaml. Leaving out the samples labelled by an infeasible expert QP made the
# student worse (Swap Goal 0.820 / 0.828 on sweep seed 0 over two seeds, its obstacle contacts up from 7.5-10 % to
# 14.5 %): those labels, the hardest to fit, are where it learns to push off an obstacle with a neighbor beside it.
# So here they count three times (dagger.infeasible_repeat: stored three times). One leg from 57348104, seed 43:
#   learn-hil train learn_hil/policies/infrep3_train.yaml --out /work/train_infrep3
base: default_train.yaml  # this recipe, with the keys below changed
seed: 43
init_checkpoint: default.pt
init_checkpoint_hash: '57348104'
dagger:
  infeasible_repeat: 3
