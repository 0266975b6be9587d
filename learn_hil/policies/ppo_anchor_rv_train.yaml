# Experiment: the anchored PPO of ppo_anchor_train.yaml (bc_weight 1000 on a replay of the labelled rollout states,
# the critic warmed up for 10 iterations) fine-tuning the shipped 1b468d4a, with the shipped recipe's expert
# (gain 1.0, 8 cm, ToF view, radio view) as the anchor and the SBC reward's filter:
#   learn-hil train learn_hil/policies/ppo_anchor_rv_train.yaml --out /work/train_ppo_anchor_rv
# Result (2026-12-13, 80 iterations, 8 min on one core): 50 held-out Swap Goal trials: ppo_079 0.855 / 0.480, the
# best selection score ppo_060 0.843, the mean weights of ppo_040..079 0.830 (1b468d4a 0.890 / 0.520): quad-quad
# contacts up (0.105, was 0.055) - no gain; not shipped.
base: ppo_anchor_train.yaml  # this recipe, with the keys below changed
seed: 24
init_checkpoint: rvleg2s20_1b468d4a.pt
init_checkpoint_hash: 1b468d4a
expert:
  class_k_gain: 1.0
  obstacle_margin_m: 0.08
  radio_view_only: true
