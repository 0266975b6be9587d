# Experiment: a training expert that keeps 7 cm from obstacle surfaces instead of 8 cm. The 10 cm teacher
# (margin10s45/46) made the student worse, with more contacts of both kinds, and it doubles the infeasible expert QPs
# (expert-flown training batches, 3 x 16 worlds x 8 drones: 0.53 % of drone-steps against 0.27 % at 8 cm; 0.22 % at
# 7 cm, whose expert alone also collides less there: 0.8 % / 1.0 % of quads with an obstacle / a quad, against
# 1.8 % / 1.8 %). So here the narrower margin, for more consistent labels in the squeeze. One leg from 57348104, seed 49:
#   learn-hil train learn_hil/policies/margin7s49_train.yaml --out /work/train_margin7s49
# Result (2026-12-14, 21 min on one core next to the other): average.pt (hash 648c8051); its weighted loss is about half
# (0.0022-0.0028 against 0.0045-0.0050: easier labels). 50 held-out Swap Goal trials, sweep seeds 0-3:
# 0.902 / 0.875 / 0.905 / 0.935, mean 0.904; overall 0.580 / 0.520 / 0.540 / 0.700, mean 0.585
# (57348104: mean 0.915, overall 0.610). Level on quad success: not shipped.
base: dropcol_train.yaml  # this recipe, with the keys below changed
seed: 49
init_checkpoint: dropcol_57348104.pt
init_checkpoint_hash: '57348104'
expert:
  obstacle_margin_m: 0.07
