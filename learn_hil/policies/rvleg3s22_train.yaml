# Experiment: a third leg of the radio-view chain, rvleg_train.yaml from the second leg rvleg2s20_1b468d4a.pt with seed 22:
#   learn-hil train learn_hil/policies/rvleg3s22_train.yaml --out /work/train_rvleg3s22
base: rvleg_train.yaml  # this recipe, with the keys below changed
seed: 22
init_checkpoint: rvleg2s20_1b468d4a.pt
init_checkpoint_hash: 1b468d4a
