# The benchmark suite: scenarios with criteria and reference values, runs on worker threads, scores.
add_rovbench_layer(suite
  SOURCES suite.cc
  PUBLIC rovbench::study
  PRIVATE fmt::fmt)
