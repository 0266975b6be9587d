# An eighth leg (thirty-third session): the shipped leg's recipe (`default_train.yaml`) once more, seed 59, from the
# seventh leg's average 810a251a (carryfullleg7_train.yaml from e6d7fd2b), with a fresh DAgger dataset. In the chain
# `carryfull8chain_train.yaml` its start is the seventh leg's average. Gave 62a8a988 (carryfull8chain_62a8a988.pt):
# Swap Goal 0.925 over seeds 0-15, level with 810a251a (default_eval.md, thirty-third session).
base: default_train.yaml  # this recipe, with the keys below changed
seed: 59
init_checkpoint: carryfull7chain_810a251a.pt
init_checkpoint_hash: 810a251a
