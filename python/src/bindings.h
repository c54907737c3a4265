// The areas of the Python module `rovbench._rovbench`, one file each; module.cc calls them in this
// order (a class before the functions whose signatures name it).
#pragma once

#include <pybind11/pybind11.h>

namespace rovbench::python {

/// rovbench.Vehicle (bind_vehicle.cc).
void BindVehicle(pybind11::module_& m);
/// rovbench.StateSpace, linearize, state_derivative, book_linear_model (bind_linear.cc).
void BindLinear(pybind11::module_& m);
/// simulate, write_result, read_result, the controllers, run_closed_loop, closed_loop_metrics
/// (bind_runs.cc).
void BindRuns(pybind11::module_& m);
/// The estimators and the book's experiments (bind_identification.cc).
void BindIdentification(pybind11::module_& m);
/// MATLAB interchange of vehicles and linear models (bind_mat.cc).
void BindMat(pybind11::module_& m);
/// montecarlo, sample_seed (bind_montecarlo.cc).
void BindMonteCarlo(pybind11::module_& m);
/// suite_list, suite_run: the benchmark suite (bind_suite.cc).
void BindSuite(pybind11::module_& m);
/// _BatchSimulator: the engine of rovbench.VecEnv / rovbench.Env (bind_learn.cc).
void BindLearn(pybind11::module_& m);

}  // namespace rovbench::python
