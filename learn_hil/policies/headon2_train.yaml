# Candidate recipe: a second head-on leg from default.pt (372de924, headon_train.yaml's average) with wall-swap
# worlds in the mix (pairs swapping head-on, straight or diagonally across, through a wall of cylinders with
# random gaps, in rooms only 1-2 m larger than the formation: the swap missions' situations, not their geometries):
#   learn-hil train learn_hil/policies/headon2_train.yaml --out /work/runs/headon2
base: headon_train.yaml
seed: 62
init_checkpoint: default.pt
init_checkpoint_hash: 372de924
scenarios:
  weights: {straight-line: 0.2, swap-goal: 0.35, circle-swap: 0.15, wall-swap: 0.2, hover: 0.1}
