# Vectorised environments for learning controllers (docs/learning.md): episodes of the benchmark ROV
# on the batched plant's SIMD lanes, with tasks, rewards, termination and autoreset.
add_rovbench_layer(learn
  SOURCES batch_simulator.cc
  PUBLIC rovbench::study
  PRIVATE fmt::fmt)
