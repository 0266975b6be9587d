# The shipped policy's whole path in one recipe (twenty-ninth session): the carry chain carryfull_train.yaml (five
# legs, each later leg starting with the DAgger samples the leg before ended with) and then the shipped leg
# carryfullleg6_train.yaml, which starts from leg 5's average with a fresh dataset (`carry_dataset` names the legs
# that carry, 2-5, so leg 6 does not):
#   OMP_NUM_THREADS=1 learn-hil train learn_hil/policies/carryfullchain_train.yaml --out /work/train_carryfullchain --workers 2 --no-eval
# Legs 1-5 are carryfull_train.yaml's (an earlier carryfull run's --out can be resumed into it: its legs 1-5 are
# kept); chain.json's same_as_recipe says whether leg 5 rebuilt aab2d91e, the warm start carryfullleg6_train.yaml
# names, and so whether leg 6 is the shipped 4e53e8a3.
# Not yet run from nothing. Time: about 80 min on the AVX-512 machine of the twenty-seventh and twenty-eighth sessions
# (carryfull's 66.4 min and about 13 for leg 6); on the twenty-ninth session's AVX2 machine about 2 h (leg 6 alone
# took 19.2 min there). Bit for bit across machines it is not: the recipe of leg 6 drawn again there gave 82d33a46,
# not 4e53e8a3 (default_eval.md), so a run from nothing is a new draw of the same recipes.
chain:
  - scratchmirror_train.yaml
  - scratchmirrorleg2_train.yaml
  - scratchsoftleg3_train.yaml
  - scratchsoftleg4_train.yaml
  - default_train.yaml
  - carryfullleg6_train.yaml
carry_dataset: [2, 3, 4, 5]
