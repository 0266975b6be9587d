# Experiment: the 8ecaca8f recipe (clip10_train.yaml, same seed and warm start) with an expert that takes its
# neighbors from the drone's radio table, as the student's observation holds them (expert.radio_view_only), not
# from the true state:
#   learn-hil train learn_hil/policies/radio_train.yaml --out /work/train_radio
# Result (2026-12-13, 23 min on one core): average.pt (iterations 7-13) on 50 held-out Swap Goal trials 0.657
# (8ecaca8f 0.703): fewer quads hit a quad (0.075, was 0.105), but more do not arrive (incomplete 0.34, was 0.16)
# - not shipped.
base: clip10_train.yaml  # this recipe, with the keys below changed
expert:
  radio_view_only: true
