# The carry chain at full epochs (carryfull_train.yaml) with the soft-fallback expert in every leg: its first two
# legs are the from-scratch chain's first two recipes with expert.soft_fallback (softmirror_train.yaml,
# softmirrorleg2_train.yaml), legs 3-5 are carryfull's, each later leg starting with the samples the leg before it
# ended with (twenty-eighth session):
#   OMP_NUM_THREADS=1 learn-hil train learn_hil/policies/carrysoftall_train.yaml --out /work/train_carrysoftall --workers 2
# Why: carryfull's aab2d91e flies Swap Goal 0.933 (level with the shipped 80809408) but the 0.2 m gap 9 of 20;
# carrying only from leg 3 on (carrysoft_train.yaml, b89d7ff9) gets the gaps back and loses Swap Goal. Legs 1-2
# differ from legs 3-5 in the expert's last-resort labels (without the soft fallback: the last safe acceleration held
# where the QP is infeasible, as near a narrow gap's cylinders). If those labels cost the gaps, this chain keeps the
# early legs' samples and loses those labels.
chain:
  - softmirror_train.yaml
  - softmirrorleg2_train.yaml
  - scratchsoftleg3_train.yaml
  - scratchsoftleg4_train.yaml
  - default_train.yaml
carry_dataset: true
