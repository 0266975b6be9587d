# Experiment: a second leg of default_train.yaml (dropcol) (samples in the 0.5 s after a drone's latest collision not stored),
# from its average default.pt, seed 27:
#   learn-hil train learn_hil/policies/dropcol2s27_train.yaml --out /work/train_dropcol2s27
base: default_train.yaml  # this recipe, with the keys below changed
seed: 27
init_checkpoint: default.pt
init_checkpoint_hash: "57348104"
