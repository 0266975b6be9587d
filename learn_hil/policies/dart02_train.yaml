# Experiment: DART-style action noise (dagger.action_noise) on one leg of the shipped recipe from the shipped policy
# 57348104, seed 34. Every drone's flown thrusts get a per-rotor offset ~ N(0, 0.02) held for 0.1 s; the labels stay
# the expert's clean thrusts, so the student sees more near misses, each labelled with the expert's recovery (the
# student's contacts come from states it rarely visits: 10 of 13 had the obstacle at 3-9 cm 50 ms before). On 8
# Swap Goal worlds flown by the student alone, sigma 0.04 took obstacle contacts from 6 % to 12 % of the drones; 0.02: 6 %.
#   learn-hil train learn_hil/policies/dart02_train.yaml --out /work/train_dart02
# Result (2026-12-13, tenth session; 23 min on one core next to another run; rebuilt bit for bit, every iteration's
# hash and the average's): average.pt (iterations 7-13, hash c2957358, kept as dart02_c2957358.pt) on 50 held-out Swap
# Goal trials, sweep seeds 0-3: 0.932 / 0.920 / 0.912 / 0.915 (mean 0.920) against 57348104's 0.905 / 0.922 / 0.890 /
# 0.943 (mean 0.915); Straight Line 0.995 / 0.960 on seeds 0 and 1 (57348104: 0.988 / 0.900, 0.993 / 0.940); hover
# 0.034-0.035 m (0.042-0.046 m); comm sweep 0.995 at every rate; but the bilateral swap with --controller learn 0.075
# (30 trials; 57348104: 0.242). Seed 3 was never used to pick anything: on it the gain of seeds 0-2 is gone. The same
# recipe with seed 35 (dart02s35_train.yaml) 0.873. Not shipped: no better on Swap Goal, worse head-on.
base: dropcol_train.yaml  # this recipe, with the keys below changed
seed: 34
init_checkpoint: dropcol_57348104.pt
init_checkpoint_hash: '57348104'
dagger:
  action_noise: 0.02
  action_noise_hold_s: 0.1
