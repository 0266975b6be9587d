# Experiment: 8ecaca8f (clip10_8ecaca8f.pt, shipped until 2026-12-13) fine-tuned by its own recipe at a lower learning rate (3e-4 -> 3e-5,
# 6 epochs per iteration) and averaged over iterations 3-13, to stay near it rather than refit:
#   learn-hil train learn_hil/policies/fine_train.yaml --out /work/train_fine
# Result (2026-12-13, 21 min on one core): the first iteration still drops it (selection Straight Line 0.98 -> 0.73);
# average.pt on 50 held-out Swap Goal trials 0.667 (8ecaca8f 0.703) - not shipped.
base: clip10_train.yaml  # this recipe, with the keys below changed
seed: 41
init_checkpoint: clip10_8ecaca8f.pt
init_checkpoint_hash: 8ecaca8f
dagger:
  epochs: 6
  lr: 0.0003
  lr_final: 3.0e-05
  average_from: 3
