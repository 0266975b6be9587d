# Experiment: a second leg of dropcol_train.yaml (samples in the 0.5 s after a drone's latest collision not stored),
# from its average dropcol_57348104.pt, seed 27:
#   learn-hil train learn_hil/policies/dropcol2s27_train.yaml --out /work/train_dropcol2s27
base: dropcol_train.yaml  # this recipe, with the keys below changed
seed: 27
init_checkpoint: dropcol_57348104.pt
init_checkpoint_hash: "57348104"
