# Candidate: the recipe of contact_cap1_train.yaml continued from its policy (7820f6bf), with the observation's
# position error capped at 1 m (layout.GOAL_POS_ERROR_CLIP_M):
#   learn-hil train learn_hil/policies/clip_train.yaml --out /work/train_clipA
# Result (2026-12-13, 14 iterations, 15 min on one core; weights of iterations 7-13 averaged, average.pt) on 50
# held-out trials: Swap Goal 0.625; with seed 12 Swap Goal 0.680, Straight Line 0.948 - not shipped. The same
# with 10 epochs per iteration at a higher learning rate is clip10_train.yaml (shipped as 8ecaca8f).
base: contact_cap1_train.yaml  # this recipe, with the keys below changed
seed: 11
init_checkpoint: contact_cap1_7820f6bf.pt
init_checkpoint_hash: 7820f6bf
dagger:
  average_from: 7
