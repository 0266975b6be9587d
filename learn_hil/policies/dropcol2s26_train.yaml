# Experiment: a second leg of the shipped recipe (default_train.yaml: the samples in the 0.5 s after a drone's latest
# collision not stored), from the shipped policy default.pt (57348104), seed 26:
#   learn-hil train learn_hil/policies/dropcol2s26_train.yaml --out /work/train_dropcol2s26
base: default_train.yaml  # this recipe, with the keys below changed
seed: 26
init_checkpoint: default.pt
init_checkpoint_hash: "57348104"
