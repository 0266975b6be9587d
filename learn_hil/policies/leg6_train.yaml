# Candidate: the recipe of contact_cap1_train.yaml run once more, from 7820f6bf (the shipped policy then):
#   learn-hil train learn_hil/policies/leg6_train.yaml --out /work/train_leg6A
# Result (2026-12-13, 14 iterations, 15 min on one core): iteration 13 (selection SL 0.94 / SG 0.71) on 50 held-out
# trials: Swap Goal 0.675 (shipped 0.645; sweep seed 1: 0.698 vs 0.640) but Straight Line 0.925 (shipped 0.970) -
# a trade, not shipped. Its iterations 7-13 averaged (as dagger.average_from: 7 would): Swap Goal 0.680, Straight
# Line 0.950. Trained before the observation's 1 m position-error cap, so it rebuilds only approximately now. With the
# contact tier at x31 instead of x11 (seed 10), iteration 12: Swap Goal 0.647.
base: contact_cap1_train.yaml  # this recipe, with the keys below changed
seed: 9
init_checkpoint: contact_cap1_7820f6bf.pt
init_checkpoint_hash: 7820f6bf
