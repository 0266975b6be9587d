# The head-on leg (headon_train.yaml, the shipped 372de924's recipe, seed 61) from the eighth leg of the path from
# nothing, 62a8a988 (carryfull8chain_train.yaml; Swap Goal 0.925), instead of from the earlier default 4e53e8a3,
# which no recipe of the current code rebuilds (thirty-fifth session). Gave 31f0883a (10.7 min with --workers 1
# beside headoncf_train.yaml): the bilateral-swap scenario 0.542 / 0.608 (experiment seeds 0 / 1, 30 trials each;
# 372de924: 0.883 / 0.950). Not committed as a checkpoint (default_eval.md, thirty-fifth session).
base: headon_train.yaml
init_checkpoint: carryfull8chain_62a8a988.pt
init_checkpoint_hash: 62a8a988
