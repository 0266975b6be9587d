# Experiment: the shipped leg with an expert whose last-resort labels are a function of the state. When a drone's
# QP has no solution even with its neighbor rows dropped, the reference SBC holds its last safe acceleration: a
# label the student cannot infer (it depends on the drone's history). Measured on 57348104's rollouts (3 batches,
# beta 0.05, 389k samples): those labels are 0.28 % of the samples, 3.1 % of the contact tier, and 12 % of the
# student's squared error (0.055 against 0.0011 on feasible labels). With expert.soft_fallback they are the
# least-violating acceleration instead (the smallest uniform slack on the obstacle and wall rows; the hardest push
# away the box allows). One leg from 57348104, seed 54:
#   learn-hil train learn_hil/policies/softfb_train.yaml --out /work/train_softfb
base: default_train.yaml  # this recipe, with the keys below changed
seed: 54
init_checkpoint: default.pt
init_checkpoint_hash: '57348104'
expert:
  soft_fallback: true
