# Leg 2 of winchain_train.yaml: scratchmirrorleg2_train.yaml with a DAgger window of 350k samples instead of 900k (the
# reservoir stays 200k), so each fitting epoch costs about half (twenty-first session; result in winchain_train.yaml).
base: scratchmirrorleg2_train.yaml  # this recipe, with the keys below changed
dagger:
  max_samples: 350000
