# carryfullchain_train.yaml and one more uncarried leg (carryfullleg7_train.yaml), thirty-third session. A run of
# carryfullchain_train.yaml's --out can be resumed into it (its six legs are kept):
#   OMP_NUM_THREADS=1 learn-hil train learn_hil/policies/carryfull7chain_train.yaml --out DIR --workers 2 --no-eval --resume
chain:
  - scratchmirror_train.yaml
  - scratchmirrorleg2_train.yaml
  - scratchsoftleg3_train.yaml
  - scratchsoftleg4_train.yaml
  - default_train.yaml
  - carryfullleg6_train.yaml
  - carryfullleg7_train.yaml
carry_dataset: [2, 3, 4, 5]
