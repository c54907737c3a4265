# The book's identification experiments and estimators (Chapter 3).
add_rovbench_layer(identification
  SOURCES experiments.cc free_decay.cc least_squares.cc methods.cc records.cc record_fits.cc
  PUBLIC rovbench::sim
  PRIVATE fmt::fmt Boost::headers)
