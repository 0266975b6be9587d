# Experiment: the third leg of the from-scratch chain (scratch1h_train.yaml -> scratchleg2_train.yaml -> this), one leg of
# default_train.yaml (seed 33) from scratchleg2's average (scratchleg2_71f21c59.pt):
#   learn-hil train learn_hil/policies/scratchleg3_train.yaml --out /work/train_scratchleg3
base: default_train.yaml  # this recipe, with the keys below changed
seed: 33
init_checkpoint: scratchleg2_71f21c59.pt
init_checkpoint_hash: 71f21c59
