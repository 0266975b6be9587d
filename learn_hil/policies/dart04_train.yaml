# Experiment: DART-style action noise (dagger.action_noise) on one leg of the shipped recipe from the shipped policy
# 57348104, seed 32. Every drone's flown thrusts get a per-rotor offset ~ N(0, 0.04) held for 0.1 s; the labels stay
# the expert's clean thrusts, so the student sees more near misses, each labelled with the expert's recovery (the
# student's contacts come from states it rarely visits: 10 of 13 had the obstacle at 3-9 cm 50 ms before). On 8
# Swap Goal worlds flown by the student alone, this noise takes obstacle contacts from 6 % to 12 % of the drones.
#   learn-hil train learn_hil/policies/dart04_train.yaml --out /work/train_dart04
# Result (2026-12-13, tenth session; 22 min on one core next to another run): average.pt (iterations 7-13, hash f190b19f)
# on 50 held-out Swap Goal trials 0.848 / 0.380 (start 57348104: 0.905 / 0.580; plain legs from it 0.845-0.890). The
# noise makes a few more contacts in the rollouts (obstacle contacts, mean over iterations: 14.5 % of the drones against
# 12.0 % in dropcol2s26), and not a better student.
base: dropcol_train.yaml  # this recipe, with the keys below changed
seed: 32
init_checkpoint: dropcol_57348104.pt
init_checkpoint_hash: '57348104'
dagger:
  action_noise: 0.04
  action_noise_hold_s: 0.1
