// MATLAB interchange: vehicles in the book's variable names and linear models for ss() (MAT files).
#include <filesystem>

#include "bindings.h"
#include "convert.h"
#include "rovbench/analysis/state_space.h"
#include "rovbench/io/mat_interchange.h"
#include "rovbench/model/vehicle.h"

namespace rovbench::python {

using namespace pybind11::literals;
namespace fs = std::filesystem;

void BindMat(py::module_& m) {
  m.def(
      "write_vehicle_mat", [](const Vehicle& v, const fs::path& path) { WriteVehicleMat(v, Str(path)); },
      "vehicle"_a, "path"_a,
      "Writes a vehicle as a MAT file in the book's variable names: m, W, B, g, rg, rb, zb, I, Ix, Iy, Iz, M "
      "(M_RB), Ma (= -M_A: the derivatives X_udot ... with their sign, so ML = M - Ma), DL, DQ, T, fT, umin, "
      "umax, name (docs/file-formats.md).");
  m.def(
      "read_vehicle_mat", [](const fs::path& path) { return ReadVehicleMat(Str(path)); }, "path"_a,
      "Reads a vehicle from a MAT file, tolerating a file with only the book's variables (Ma, DL, DQ, T, W, "
      "B, zb or rb, m or M, I or Ix/Iy/Iz or M; defaults g = 9.81, fT = 1, +-100 V). InputError naming the "
      "file and the variable.");
  m.def(
      "write_state_space_mat",
      [](const StateSpace& s, const fs::path& path) { WriteStateSpaceMat(s, Str(path)); }, "model"_a,
      "path"_a,
      "Writes A, B, C, D, Ts and StateName, InputName, OutputName (cell arrays) for MATLAB's ss().");
  m.def(
      "read_state_space_mat", [](const fs::path& path) { return ReadStateSpaceMat(Str(path)); }, "path"_a,
      "Reads A, B, C, D (required), Ts and the name cell arrays (optional) from a MAT file.");
}

}  // namespace rovbench::python
