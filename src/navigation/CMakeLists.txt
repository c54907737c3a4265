# Closed-loop navigation: sensor models and the EKF on the vehicle's own model (fmt for messages).
add_rovbench_layer(navigation
  SOURCES sensors.cc ekf.cc
  PUBLIC rovbench::model Eigen3::Eigen
  PRIVATE fmt::fmt)
