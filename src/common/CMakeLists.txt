# Errors, angles, the pseudoinverse, portable random draws: what every layer uses.
add_rovbench_layer(common
  SOURCES errors.cc linalg.cc random.cc
  PUBLIC Eigen3::Eigen
  PRIVATE fmt::fmt Boost::headers)
