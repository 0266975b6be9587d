# The carry chain (carrychain_train.yaml) with its fitting epochs moved to the last leg (twenty-third session):
#   OMP_NUM_THREADS=1 learn-hil train learn_hil/policies/carrytail_train.yaml --out /work/train_carrytail --workers 2
# Why: within a carried leg one epoch already reaches the leg's loss (carrychain leg 5: first epoch 0.00320, fifth
# 0.00317), while the last leg's epochs are worth about 0.01 of Swap Goal (epochs5_train.yaml against the shipped
# leg). So legs 2-4 fit 2 epochs (tailleg*_train.yaml) and the last leg is the shipped leg with its 10.
chain:
  - halfleg1_train.yaml
  - tailleg2_train.yaml
  - tailleg3_train.yaml
  - tailleg4_train.yaml
  - default_train.yaml
carry_dataset: true
