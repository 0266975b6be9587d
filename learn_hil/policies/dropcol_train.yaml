# Experiment: a leg of the radio-view recipe from the shipped default.pt (1b468d4a) that does not store the samples
# of a drone in the 0.5 s after its latest collision (dagger.drop_after_collision_s): the bounce and spin-kick
# recovery is 0.5 % of the student's samples but 14 % of its weighted imitation loss (they sit in the contact tier),
# and a collided drone's success no longer depends on it; seed 25:
#   learn-hil train learn_hil/policies/dropcol_train.yaml --out /work/train_dropcol
# Result (2026-12-13, eighth session, 34 min on one core next to two other runs): average.pt (iterations 7-13) =
# dropcol_57348104.pt; 50 held-out Swap Goal trials 0.905 / 0.580 (sweep seed 1: 0.922 / 0.620), hover 0.042-0.046 m
# (warm start 1b468d4a: 0.890 / 0.520, seed 1 0.900 / 0.580; 0.020-0.023 m).
base: rvleg_train.yaml  # this recipe, with the keys below changed
seed: 25
init_checkpoint: default.pt
init_checkpoint_hash: 1b468d4a
dagger:
  drop_after_collision_s: 0.5
