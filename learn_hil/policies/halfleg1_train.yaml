# Leg 1 of halfchain_train.yaml: the mirrored scratch hour (scratchmirror_train.yaml) with half its fitting epochs,
# 3 instead of 6 an iteration (twentieth session).
base: scratchmirror_train.yaml  # this recipe, with the keys below changed
dagger:
  epochs: 3
