# Experiment: the 8ecaca8f recipe (clip10_train.yaml) continued from 8ecaca8f (clip10_8ecaca8f.pt, shipped until 2026-12-13) with an expert
# that keeps 6 cm from obstacle surfaces instead of 5 cm (expert.obstacle_margin_m; the collision check fires at the
# 4.6 cm arm, so the reference expert keeps only 4 mm in hand):
#   learn-hil train learn_hil/policies/margin_train.yaml --out /work/train_margin
# Result (2026-12-13, 27 min on one core): average.pt (iterations 7-13) on 50 held-out Swap Goal trials 0.623
# (8ecaca8f 0.703): obstacle contacts about the same (0.270, was 0.258), more quads not arriving (incomplete 0.42, was 0.16).
# The safer teacher (Swap Goal 0.912 alone, 20 trials) teaches a slower, stuck student - not shipped.
base: clip10_train.yaml  # this recipe, with the keys below changed
seed: 31
init_checkpoint: clip10_8ecaca8f.pt
init_checkpoint_hash: 8ecaca8f
expert:
  obstacle_margin_m: 0.06
