# Candidate recipe: headon_train.yaml's leg once more (seed 63) from its average 372de924 (default.pt), its hover
# worlds in small rooms at random yaws (scenarios.hover_near_walls: goals 0.4-0.9 m from walls at every angle to the
# heading, as in the corners of bilateral_swap.yaml's 4 x 4 m room) and at 0.15:
#   learn-hil train learn_hil/policies/headonwalls_train.yaml --out /work/runs/headonwalls
base: headon_train.yaml
seed: 63
init_checkpoint: default.pt
init_checkpoint_hash: 372de924
scenarios:
  weights: {straight-line: 0.25, swap-goal: 0.35, circle-swap: 0.25, hover: 0.15}
  hover_near_walls: true
