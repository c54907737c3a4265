# The Python module `rovbench` (pybind11, numpy): build/<preset>/python/rovbench/{__init__.py,
# _rovbench*.so}, imported with PYTHONPATH=build/<preset>/python (docs/python.md). Not in the sanitizer
# build: an ASan extension needs libasan preloaded into the interpreter.
# Debian's interpreter, where python3-numpy and python3-pytest live (the `python3` first on PATH may
# be another one without them).
set(Python_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "Python interpreter of the rovbench module")
find_package(Python 3 REQUIRED COMPONENTS Interpreter Development.Module)
# For the install rules at the top level (cmake/rovbench_install.cmake): pythonX.Y/site-packages.
set(ROVBENCH_PYTHON_VERSION ${Python_VERSION_MAJOR}.${Python_VERSION_MINOR} PARENT_SCOPE)
find_package(pybind11 2.10 CONFIG REQUIRED)
# NO_EXTRAS: no LTO; the static libraries are not LTO objects, and the LTO link costs a minute here.
pybind11_add_module(rovbench_python MODULE NO_EXTRAS src/module.cc src/convert.cc src/bind_vehicle.cc
  src/bind_linear.cc src/bind_runs.cc src/bind_identification.cc src/bind_mat.cc src/bind_montecarlo.cc
  src/bind_controller.cc src/bind_suite.cc src/bind_learn.cc)
set(ROVBENCH_PYTHON_OUT ${PROJECT_BINARY_DIR}/python/rovbench)
set_target_properties(rovbench_python PROPERTIES OUTPUT_NAME _rovbench LIBRARY_OUTPUT_DIRECTORY ${ROVBENCH_PYTHON_OUT})
target_link_libraries(rovbench_python PRIVATE rovbench::rovbench fmt::fmt)
# The package's pure-Python files (__init__.py, controller.py, envs.py, exec_shim.py, dask.py, py.typed) beside
# the extension.
file(GLOB rovbench_py_files CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/rovbench/*.py
  ${CMAKE_CURRENT_SOURCE_DIR}/rovbench/py.typed)
# The type stubs (_rovbench.pyi) come from the built extension itself (mypy's stubgen reads the
# signatures pybind11 gives each function, make_stubs.py), so they never drift from it.
add_custom_command(TARGET rovbench_python POST_BUILD
  COMMAND ${CMAKE_COMMAND} -E copy_if_different ${rovbench_py_files} ${ROVBENCH_PYTHON_OUT}/
  COMMAND ${CMAKE_COMMAND} -E env PYTHONPATH=${PROJECT_BINARY_DIR}/python
          ${Python_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/make_stubs.py ${PROJECT_BINARY_DIR}/python
  COMMENT "stubgen: rovbench/_rovbench.pyi")
