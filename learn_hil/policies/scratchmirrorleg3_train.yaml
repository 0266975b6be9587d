# Experiment: the from-scratch chain with mirrored fitting samples, leg 3: one leg of the shipped recipe with
# dagger.mirror (seed 33, paired with scratchleg3_train.yaml) from scratchmirrorleg2's average
# (scratchmirrorleg2_1d734f6b.pt, recipe scratchmirrorleg2_train.yaml):
#   learn-hil train learn_hil/policies/scratchmirrorleg3_train.yaml --out /work/train_scratchmirrorleg3
base: default_train.yaml  # this recipe, with the keys below changed
seed: 33
init_checkpoint: scratchmirrorleg2_1d734f6b.pt
init_checkpoint_hash: 1d734f6b
dagger:
  mirror: true
