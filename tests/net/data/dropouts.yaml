# A camera that misses a third of the objects in each frame (tests of --vision-model camera).
vision:
  dropout_probability: 0.3
