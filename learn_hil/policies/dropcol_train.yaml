# Experiment: a leg of the radio-view recipe from the shipped default.pt (1b468d4a) that does not store the samples
# of a drone in the 0.5 s after its latest collision (dagger.drop_after_collision_s): the bounce and spin-kick
# recovery is 0.5 % of the student's samples but 14 % of its weighted imitation loss (they sit in the contact tier),
# and a collided drone's success no longer depends on it; seed 25:
#   learn-hil train learn_hil/policies/dropcol_train.yaml --out /work/train_dropcol
base: rvleg_train.yaml  # this recipe, with the keys below changed
seed: 25
init_checkpoint: default.pt
init_checkpoint_hash: 1b468d4a
dagger:
  drop_after_collision_s: 0.5
