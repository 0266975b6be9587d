# A seventh leg (thirty-third session): the shipped leg's recipe (`default_train.yaml`, as carryfullleg6_train.yaml)
# once more, seed 58, from the one-command chain's average e6d7fd2b, with a fresh DAgger dataset: does one more
# uncarried leg close the from-nothing draws' gap to the shipped 4e53e8a3? In the chain `carryfull7chain_train.yaml`
# its start is the sixth leg's average (e6d7fd2b there too). Gave 810a251a (carryfull7chain_810a251a.pt): Swap Goal
# 0.924 over seeds 0-15, +0.011 over e6d7fd2b, but 10 of 20 at the 0.2 m gap (default_eval.md, thirty-third session).
#   OMP_NUM_THREADS=1 learn-hil train learn_hil/policies/carryfullleg7_train.yaml --out DIR --workers 2 --no-eval
base: default_train.yaml  # this recipe, with the keys below changed
seed: 58
init_checkpoint: carryfullchain_e6d7fd2b.pt
init_checkpoint_hash: e6d7fd2b
