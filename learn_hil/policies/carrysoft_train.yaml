# The carry chain at full epochs (carryfull_train.yaml) carrying only from the expert's change on: the from-scratch
# chain's legs 3-5 (the soft-fallback expert) from its committed leg 2, 1d734f6b (scratchmirrorleg2_1d734f6b.pt),
# each later leg starting with the samples the leg before it ended with (twenty-seventh session):
#   OMP_NUM_THREADS=1 learn-hil train learn_hil/policies/carrysoft_train.yaml --out /work/train_carrysoft --workers 2
# Why: every chain that carried its samples from leg 1 lost narrow gaps the uncarried chains fly (the gap test at
# 0.2 m: aab2d91e 9 of 20, a1d36c81 0 of 20, cf911843 0 of 20 and 0 at 0.3 m; 80809408 and 064b13d5 20 of 20). The
# guess: legs 1-2's labels (no soft fallback: the last safe acceleration held where the QP is infeasible, as near a
# narrow gap's cylinders) and their students' states stay in the carried samples of legs 3-5.
chain:
  - scratchsoftleg3_train.yaml
  - scratchsoftleg4_train.yaml
  - default_train.yaml
carry_dataset: true
# Result (--workers 2 --no-eval; leg 1 beside a CI run): 15.7 + 15.3 + 14.7 = 45.7 min, 1d734f6b -> 66905f0e ->
# 07bd0ffb -> b89d7ff9 (carrysoft_b89d7ff9.pt). The gap test: 1.00 / 1.00 / 1.00 / 0.95 / 1.00 at 0.6-0.2 m (one hit
# at 0.3 m), the narrow gaps back. Swap Goal, sweep seeds 0-3 only (time): 0.895 / 0.902 / 0.900 / 0.943, mean 0.910:
# -0.011 against aab2d91e (standard error 0.003, lower on 4), -0.021 against 80809408, level with 3ea4d7f4. So the
# gaps come back with the early legs left out of the carrying, and so does the Swap Goal deficit. Not shipped.
# The labels are not the cause: carrysoftall_train.yaml (the soft fallback in every leg, all carried) loses gaps too.
