# The carry chain (carrychain_train.yaml) with every leg's full epochs, the from-scratch chain's recipes
# (scratchchain_train.yaml: leg 1 at 6 epochs, legs 2-5 at 10) with the DAgger dataset carried from leg to leg
# (twenty-seventh session):
#   OMP_NUM_THREADS=1 learn-hil train learn_hil/policies/carryfull_train.yaml --out /work/train_carryfull --workers 2
# Why: carrying the dataset bought +0.019 at half epochs (cf911843 against 034708c0), and halving the epochs cost about
# 0.03 over five legs; the fit kernel (learn_hil/native/actor_fit.c) makes the full epochs affordable.
chain:
  - scratchmirror_train.yaml
  - scratchmirrorleg2_train.yaml
  - scratchsoftleg3_train.yaml
  - scratchsoftleg4_train.yaml
  - default_train.yaml
carry_dataset: true
