# The head-on leg (headon_train.yaml, the shipped 372de924's recipe) from cf037299, the second draw of the path from
# nothing (carryfullchain_train.yaml --seed-offset 1000; Swap Goal 0.924), with the seed that draw gives this leg
# (61 + 1000), instead of from the earlier default 4e53e8a3, which no recipe of the current code rebuilds
# (thirty-fifth session). Gave 2e0ea91b (10.7 min with --workers 1 beside headon8_train.yaml): the bilateral-swap
# scenario 0.542 / 0.575 / 0.600 (experiment seeds 0-2, 30 trials each; 372de924 0.883 / 0.950 / 0.867)
# (default_eval.md, thirty-fifth session).
base: headon_train.yaml
seed: 1061
init_checkpoint: carryfullchain_cf037299.pt
init_checkpoint_hash: cf037299
