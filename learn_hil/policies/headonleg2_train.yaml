# Candidate recipe: headon_train.yaml's leg once more (seed 62) from its average 372de924 (default.pt):
#   learn-hil train learn_hil/policies/headonleg2_train.yaml --out /work/runs/headonleg2
base: headon_train.yaml
seed: 62
init_checkpoint: default.pt
init_checkpoint_hash: 372de924
