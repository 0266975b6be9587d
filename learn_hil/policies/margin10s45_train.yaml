# Experiment: a training expert that keeps 10 cm from obstacle surfaces instead of 8 cm (expert alone, 50 Swap Goal
# trials: 0.978 against 0.990). In 10 of 13 obstacle contacts the student misses the expert's last-centimetre push;
# a teacher with more room leaves it more in hand. One leg from 57348104, seed 45:
#   learn-hil train learn_hil/policies/margin10s45_train.yaml --out /work/train_margin10s45
# Result (2026-12-14, 24 min on one core next to the other): average.pt (hash 77313130), 50 held-out Swap Goal trials,
# sweep seed 0: 0.828 / 0.420, seed 1: 0.838 / 0.480; incomplete 0.10 / 0.14, quad-quad 0.115 / 0.098, obstacle 0.138 / 0.117
# (57348104: 0.905 / 0.580 and 0.922 / 0.620, obstacle contacts 0.075 on seed 0). Worse on every count: stopped after
# two sweep seeds, not shipped.
base: dropcol_train.yaml  # this recipe, with the keys below changed
seed: 45
init_checkpoint: dropcol_57348104.pt
init_checkpoint_hash: '57348104'
expert:
  obstacle_margin_m: 0.10
