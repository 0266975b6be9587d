# A sixth leg on top of halfchain_train.yaml (twentieth session): the shipped leg with 5 fitting epochs
# (epochs5_train.yaml) once more, from the chain's average 034708c0, with a new seed:
#   OMP_NUM_THREADS=1 learn-hil train learn_hil/policies/halfleg6_train.yaml --out /work/train_halfleg6 --workers 2
base: epochs5_train.yaml  # this recipe, with the keys below changed
seed: 57
init_checkpoint: halfchain_034708c0.pt
init_checkpoint_hash: 034708c0
