# Leg 3 of halfchain_train.yaml: scratchsoftleg3_train.yaml with half its fitting epochs, 5 instead of 10 an iteration
# (twentieth session). In the chain it starts from leg 2's average, not from the init_checkpoint its base names.
base: scratchsoftleg3_train.yaml  # this recipe, with the keys below changed
dagger:
  epochs: 5
