# Experiment: a second leg of the shipped recipe (default_train.yaml: the samples in the 0.5 s after a drone's latest
# collision not stored), from the shipped policy default.pt (57348104), seed 27:
#   learn-hil train learn_hil/policies/dropcol2s27_train.yaml --out /work/train_dropcol2s27
base: default_train.yaml  # this recipe, with the keys below changed
seed: 27
init_checkpoint: default.pt
init_checkpoint_hash: "57348104"
