# Experiment: the shipped leg with left-right mirrored samples (dagger.mirror): each fitting sample is replaced by its
# mirror image (y -> -y of the world and the body, rotors m1 <-> m4, m2 <-> m3) with probability 1/2. The mirror is an
# exact symmetry of the simulator, the ToF model and the expert (tests/test_mirror.py: a mirrored swap-goal flight
# matches to 1e-15 for 12 s). The student's contact-tier error is a generalisation gap (a wide net fits its training
# worlds to 0.0067 and held-out ones to 0.0101): the mirror doubles the distinct encounters. One leg from 57348104,
# seed 53:
#   learn-hil train learn_hil/policies/mirror_train.yaml --out /work/train_mirror
# Result (2026-12-14, thirteenth session; 21.7 min on one core next to another run): average.pt (iterations 7-13,
# hash 3c704d57); weighted loss 0.0030-0.0034. 50 held-out Swap Goal trials, sweep seeds 0-3:
# 0.905 / 0.892 / 0.890 / 0.948, mean 0.909 (57348104: mean 0.915). Level: twice the distinct encounters do not
# lower the contacts (quad-quad 3.3-7.0 %, obstacle 3.3-8.3 % of the quads). The shipped policy itself made
# mirror-symmetric at test time (the mean of its thrusts and the permuted thrusts of the mirrored observation,
# flown through a throwaway wrapper of LearnController, not kept; sweep seed 0): 0.895 against 0.905. Not shipped.
base: dropcol_train.yaml  # this recipe, with the keys below changed
seed: 53
init_checkpoint: dropcol_57348104.pt
init_checkpoint_hash: '57348104'
dagger:
  mirror: true
