# A sixth leg on top of halfchain_train.yaml (twentieth session): the shipped leg with 5 fitting epochs
# (epochs5_train.yaml) once more, from the chain's average 034708c0, with a new seed:
#   OMP_NUM_THREADS=1 learn-hil train learn_hil/policies/halfleg6_train.yaml --out /work/train_halfleg6 --workers 2
# Result: 15.1 min (twentieth session, AMD EPYC with AVX-512, --workers 2, nothing else running), average 93408089.
# Swap Goal, 50 trials per sweep seed: 0.860 / 0.948 / 0.897 / 0.930 / 0.912 / 0.870 / 0.897 / 0.892 on seeds 0-7
# (mean 0.901), 0.910 / 0.902 / 0.895 / 0.905 / 0.897 / 0.885 / 0.868 / 0.897 on 8-15 (0.895); over the 16 0.898,
# +0.004 against 034708c0 (paired standard error 0.005): level, so a sixth half leg does not close the gap to the
# 10-epoch leg (its rebuild 3ea4d7f4: 0.919) or the SBC (0.073 below). Not shipped.
base: epochs5_train.yaml  # this recipe, with the keys below changed
seed: 57
init_checkpoint: halfchain_034708c0.pt
init_checkpoint_hash: 034708c0
