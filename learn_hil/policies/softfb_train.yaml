# Experiment: the shipped leg with an expert whose last-resort labels are a function of the state. When a drone's
# QP has no solution even with its neighbor rows dropped, the reference SBC holds its last safe acceleration: a
# label the student cannot infer (it depends on the drone's history). Measured on 57348104's rollouts (3 batches,
# beta 0.05, 389k samples): those labels are 0.28 % of the samples, 3.1 % of the contact tier, and 12 % of the
# student's squared error (0.055 against 0.0011 on feasible labels). With expert.soft_fallback they are the
# least-violating acceleration instead (the smallest uniform slack on the obstacle and wall rows; the hardest push
# away the box allows). One leg from 57348104, seed 54:
#   learn-hil train learn_hil/policies/softfb_train.yaml --out /work/train_softfb
# Result (2026-12-19, fourteenth session; 92.6 min on one core next to another run, on a machine about 4x slower than
# the thirteenth session's): average.pt (iterations 7-13, hash a8c61ddb, not kept). 50 held-out Swap Goal trials:
# sweep seeds 0 / 1 / 2: 0.878 / 0.875 / 0.882, mean 0.878 (57348104: 0.905 / 0.922 / 0.890), more quad-quad and obstacle contacts
# (seed 0: 8.75 % / 9 % of the quads, against 57348104's 4.5 % / 7.5 %). Worse: not shipped.
base: dropcol_train.yaml  # this recipe, with the keys below changed
seed: 54
init_checkpoint: dropcol_57348104.pt
init_checkpoint_hash: '57348104'
expert:
  soft_fallback: true
