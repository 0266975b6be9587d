# Experiment: a second leg of the shipped recipe (dropcol_train.yaml: the samples in the 0.5 s after a drone's latest
# collision not stored), from the shipped policy dropcol_57348104.pt (57348104), seed 26:
#   learn-hil train learn_hil/policies/dropcol2s26_train.yaml --out /work/train_dropcol2s26
base: dropcol_train.yaml  # this recipe, with the keys below changed
seed: 26
init_checkpoint: dropcol_57348104.pt
init_checkpoint_hash: "57348104"
