# The app layer: requests from the command line and the Python module turned into validated
# vehicles, scenarios and controller specs, the same way for both.
add_rovbench_layer(app
  SOURCES requests.cc
  PUBLIC rovbench::io
  PRIVATE fmt::fmt)
