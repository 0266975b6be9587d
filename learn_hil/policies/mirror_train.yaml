# Experiment: the shipped leg with left-right mirrored samples (dagger.mirror): each fitting sample is replaced by its
# mirror image (y -> -y of the world and the body, rotors m1 <-> m4, m2 <-> m3) with probability 1/2. The mirror is an
# exact symmetry of the simulator, the ToF model and the expert (tests/test_mirror.py: a mirrored swap-goal flight
# matches to 1e-15 for 12 s). The student's contact-tier error is a generalisation gap (a wide net fits its training
# worlds to 0.0067 and held-out ones to 0.0101): the mirror doubles the distinct encounters. One leg from 57348104,
# seed 53:
#   learn-hil train learn_hil/policies/mirror_train.yaml --out /work/train_mirror
base: default_train.yaml  # this recipe, with the keys below changed
seed: 53
init_checkpoint: default.pt
init_checkpoint_hash: '57348104'
dagger:
  mirror: true
