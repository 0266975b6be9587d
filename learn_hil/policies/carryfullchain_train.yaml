# The shipped policy's whole path in one recipe (twenty-ninth session): the carry chain carryfull_train.yaml (five
# legs, each later leg starting with the DAgger samples the leg before ended with) and then the shipped leg
# carryfullleg6_train.yaml, which starts from leg 5's average with a fresh dataset (`carry_dataset` names the legs
# that carry, 2-5, so leg 6 does not):
#   OMP_NUM_THREADS=1 learn-hil train learn_hil/policies/carryfullchain_train.yaml --out /work/train_carryfullchain --workers 2 --no-eval
# Legs 1-5 are carryfull_train.yaml's (an earlier carryfull run's --out can be resumed into it: its legs 1-5 are
# kept); chain.json's same_as_recipe says whether leg 5 rebuilt aab2d91e, the warm start carryfullleg6_train.yaml
# names, and so whether leg 6 is the shipped 4e53e8a3.
# Run from nothing (thirtieth session, the code that draws the same bits whichever CPU kernels torch picks; an AVX2
# AMD EPYC, 2 cores): 111.8 min (26.9 + 18.7 + 19.0 + 19.0 + 17.0 + 11.1), 471eac72 -> 05c59d1e -> 87574f1b ->
# 536b9d7a -> 03cb7033 -> e6d7fd2b (carryfullchain_e6d7fd2b.pt): every gap 20 of 20, Swap Goal 0.913 on seeds 0-7,
# 0.024 below the shipped 4e53e8a3 and 0.064 below the SBC (default_eval.md). About 80 min estimated on the AVX-512
# machine of the twenty-seventh and twenty-eighth sessions (carryfull's 66.4 min and about 13 for leg 6). A run from
# nothing is a new draw of the same recipes: no recipe rebuilds a checkpoint trained by the code before.
chain:
  - scratchmirror_train.yaml
  - scratchmirrorleg2_train.yaml
  - scratchsoftleg3_train.yaml
  - scratchsoftleg4_train.yaml
  - default_train.yaml
  - carryfullleg6_train.yaml
carry_dataset: [2, 3, 4, 5]
