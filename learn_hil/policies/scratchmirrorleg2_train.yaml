# Experiment: the from-scratch chain with mirrored fitting samples, leg 2: one leg of the shipped recipe with
# dagger.mirror (seed 31, paired with scratchleg2_train.yaml) from scratchmirror's average
# (scratchmirror_56689625.pt, recipe scratchmirror_train.yaml):
#   learn-hil train learn_hil/policies/scratchmirrorleg2_train.yaml --out /work/train_scratchmirrorleg2
base: default_train.yaml  # this recipe, with the keys below changed
seed: 31
init_checkpoint: scratchmirror_56689625.pt
init_checkpoint_hash: '56689625'
dagger:
  mirror: true
