# The carry chain (carrychain_train.yaml) with a sixth leg, the shipped leg with 5 fitting epochs once more with a
# new seed (halfleg6_train.yaml), also starting with the samples the fifth leg ended with (twenty-fifth session):
#   OMP_NUM_THREADS=1 learn-hil train learn_hil/policies/carryleg6_train.yaml --out DIR --workers 2 --no-eval
# Run here as the carry chain's legs 1-5 kept (/work/train_carrychain2, cf911843) and `--resume`, which trains only
# the new leg, bit for bit as in one go.
chain:
  - halfleg1_train.yaml
  - halfleg2_train.yaml
  - halfleg3_train.yaml
  - halfleg4_train.yaml
  - epochs5_train.yaml
  - halfleg6_train.yaml
carry_dataset: true
