# Experiment: dense sampling near contact. An offline test (2026-12-13, eleventh session) showed the student's
# residual is in the last centimetres and is a matter of too few samples there: on held-out worlds the contact tier
# (ToF < 0.12 m) costs 0.0094 against 0.0007 beyond 0.3 m; a warm-started network given more input (an inverse-range
# ToF feature, the previous ToF frame, or even the true state error and the true nearest obstacle surfaces) does
# not lower it (0.0091-0.0093), and a wide MLP on all of it fits it to 0.0067 on its training worlds but 0.0101 on
# held-out ones. So this leg stores the states of drones within the contact radii (dagger.dense_tof_m /
# dense_neighbor_m = contact_tof_m / contact_neighbor_m) at every control step, not every third: three times the
# contact-tier samples at the same rollout cost. One leg of the shipped recipe from 57348104, seed 40:
#   learn-hil train learn_hil/policies/dense12_train.yaml --out /work/train_dense12
# Result (2026-12-13, 23 min on one core next to dense12w): the contact radii add 23 % to the samples;
# average.pt (iterations 7-13, hash 13db2bc8) on 50 held-out Swap Goal trials, sweep seeds 0-3: 0.873 / 0.915 /
# 0.870 / 0.925, mean 0.896 (57348104: 0.915). More samples of the same encounters do not help: consecutive control
# steps of one encounter are nearly the same state, not new ones.
base: dropcol_train.yaml  # this recipe, with the keys below changed
seed: 40
init_checkpoint: dropcol_57348104.pt
init_checkpoint_hash: '57348104'
dagger:
  dense_tof_m: 0.12
  dense_neighbor_m: 0.15
