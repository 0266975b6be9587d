# Experiment: DART-style action noise (dagger.action_noise) on one leg of the shipped recipe from the shipped policy
# 57348104, seed 34. Every drone's flown thrusts get a per-rotor offset ~ N(0, 0.02) held for 0.1 s; the labels stay
# the expert's clean thrusts, so the student sees more near misses, each labelled with the expert's recovery (the
# student's contacts come from states it rarely visits: 10 of 13 had the obstacle at 3-9 cm 50 ms before). On 8
# Swap Goal worlds flown by the student alone, sigma 0.04 took obstacle contacts from 6 % to 12 % of the drones; 0.02: 6 %.
#   learn-hil train learn_hil/policies/dart02_train.yaml --out /work/train_dart02
base: default_train.yaml  # this recipe, with the keys below changed
seed: 34
init_checkpoint: default.pt
init_checkpoint_hash: '57348104'
dagger:
  action_noise: 0.02
  action_noise_hold_s: 0.1
