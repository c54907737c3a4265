# Monte Carlo robustness studies on worker threads.
add_rovbench_layer(study
  SOURCES uncertainty.cc montecarlo.cc journal.cc
  PUBLIC rovbench::sim Threads::Threads
  PRIVATE fmt::fmt)
