# The app layer: requests from the command line and the Python module turned into validated
# vehicles, scenarios and controller specs, the same way for both.
add_rovbench_layer(app
  SOURCES requests.cc external.cc
  PUBLIC rovbench::io rovbench::bridge
  PRIVATE fmt::fmt)
# Where --python finds the Python package and interpreter (app/external.h).
target_compile_definitions(rovbench_app PRIVATE
  ROVBENCH_PYTHON_BUILD_DIR="${PROJECT_BINARY_DIR}/python"
  ROVBENCH_PYTHON_EXECUTABLE="/usr/bin/python3"
  ROVBENCH_INSTALL_LIBDIR="${CMAKE_INSTALL_LIBDIR}")
