# The vehicle and its 6-DOF dynamics: Eigen only (fmt for messages, inside).
add_rovbench_layer(model
  SOURCES vehicle.cc thruster.cc dynamics.cc reduced_models.cc
  PUBLIC rovbench::common Eigen3::Eigen
  PRIVATE fmt::fmt)
