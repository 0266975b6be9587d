# Experiment: a second leg of default_train.yaml (dropcol) (samples in the 0.5 s after a drone's latest collision not stored),
# from its average default.pt, seed 26:
#   learn-hil train learn_hil/policies/dropcol2s26_train.yaml --out /work/train_dropcol2s26
base: default_train.yaml  # this recipe, with the keys below changed
seed: 26
init_checkpoint: default.pt
init_checkpoint_hash: "57348104"
