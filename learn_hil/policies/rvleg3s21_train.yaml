# Experiment: a third leg of the radio-view chain, rvleg_train.yaml from the second leg rvleg2s20_1b468d4a.pt with seed 21:
#   learn-hil train learn_hil/policies/rvleg3s21_train.yaml --out /work/train_rvleg3s21
base: rvleg_train.yaml  # this recipe, with the keys below changed
seed: 21
init_checkpoint: rvleg2s20_1b468d4a.pt
init_checkpoint_hash: 1b468d4a
