# The recipe of 57348104 (dropcol_57348104.pt; named default_train.yaml while it was the shipped default, until
# 2026-12-20, sixteenth session): one leg of the radio-view recipe
# (rvleg_train.yaml) from 1b468d4a (rvleg2s20_1b468d4a.pt, recipe rvleg2s20_train.yaml) that does not store the
# samples of a drone in the 0.5 s after its latest collision (dagger.drop_after_collision_s; see default_eval.md):
#   learn-hil train learn_hil/policies/dropcol_train.yaml --out /work/train_dropcol
# Why: the bounce and spin-kick recovery after a contact is 0.5 % of the student's samples but 14 % of its weighted
# imitation loss (those samples sit in the contact tier), and a collided drone's success no longer depends on it.
# Seed 25; the weights of iterations 7-13 are averaged into average.pt -> dropcol_57348104.pt. 14 iterations, 34 min on one
# core next to two other runs. 50 held-out Swap Goal trials: 0.905 / 0.580 (sweep seeds 1 and 2: 0.922 / 0.620,
# 0.890 / 0.540), hover 0.042-0.046 m (1b468d4a: 0.890 / 0.520, seeds 1 and 2 0.900 / 0.580, 0.870 / 0.460;
# 0.020-0.023 m). Two further legs from it (dropcol2s26, dropcol2s27): 0.890 / 0.887, no better.
# The same leg with a 0.25 s / 1.0 s window (dropw025, dropw10): 0.845 / 0.860, so the window's share of the gain
# cannot be told apart from the seed's.
base: rvleg_train.yaml  # this recipe, with the keys below changed
seed: 25
init_checkpoint: rvleg2s20_1b468d4a.pt
init_checkpoint_hash: 1b468d4a
dagger:
  drop_after_collision_s: 0.5
