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
# Result (--workers 2 --no-eval, nothing else running): 18.7 + 15.2 + 12.8 + 13.7 + 12.2 = 72.7 min from nothing (leg 1
# 18.7 min against carryfull's 14.1: the soft fallback on a poor student's many infeasible QPs), legs 842f58c8 ->
# 8058eca6 -> fa4c5419 -> 422c36d7 -> 548e3dd1 (not kept). The gap test, 0.6-0.2 m: 1.00 / 1.00 / 1.00 / 0.65 / 1.00;
# its legs 2-4 lose other gaps (leg 2: 0.4 m 0 of 20; leg 3: 0.3 m 3 of 20, 0.2 m 1 of 20; leg 4: 0.3 m 18 of 20),
# where every uncarried leg measured passes them all. Swap Goal, 50 trials per sweep seed: seeds 0-7 0.902 / 0.915 /
# 0.910 / 0.950 / 0.943 / 0.912 / 0.930 / 0.897 (0.920), seeds 8-15 0.927 / 0.927 / 0.940 / 0.890 / 0.910 / 0.902 /
# 0.890 / 0.922 (0.914); over the 16 0.917: -0.016 against aab2d91e (standard error 0.005, lower on 12), -0.013
# against 80809408, 0.055 below the SBC. So the labels are not what costs the gaps: the carrying is. Not shipped.
