// rovbench.Vehicle: every physical parameter of a 6-DOF ROV, read and written as numpy arrays,
// loaded and saved as YAML or MAT files, compared and pickled.
#include <fmt/format.h>

#include <cstdio>
#include <filesystem>
#include <string>

#include "bindings.h"
#include "convert.h"
#include "rovbench/common/errors.h"
#include "rovbench/io/atomic_file.h"
#include "rovbench/io/mat_interchange.h"
#include "rovbench/io/vehicle_yaml.h"
#include "rovbench/model/dynamics.h"
#include "rovbench/model/vehicle.h"

namespace rovbench::python {

using namespace pybind11::literals;
namespace fs = std::filesystem;

void BindVehicle(py::module_& m) {
  py::class_<Vehicle> cls(m, "Vehicle", R"doc(
A complete vehicle (model/vehicle.h): every physical parameter of a 6-DOF ROV, SI units, matrices
6x6 in the order [u v w p q r]. Vehicle() is empty (every number zero); start from
Vehicle.benchmark() or Vehicle.load(path). Array properties return read-only copies: to change
one, assign a whole new array (e.g. a = v.added_mass.copy(); a[2, 2] = 130; v.added_mass = a).
)doc");
  cls.def(py::init<>())
      .def_static("benchmark", &BenchmarkVehicle,
                  "The built-in benchmark ROV of Table 3.11 and Eq. 3.8 (docs/model.md, the benchmark "
                  "vehicle): 75 kg, W = "
                  "B = 735.75 N.")
      .def_static(
          "load", [](const fs::path& path) { return LoadVehicle(Str(path)); }, "path"_a,
          "Reads a vehicle file: YAML (a vehicle or a vehicle patch, docs/file-formats.md) or a MAT file "
          "(.mat: the book's variable names, see read_vehicle_mat). InputError naming the file, line and "
          "key.")
      .def_static(
          "from_yaml",
          [](const std::string& text, const std::string& source) { return VehicleFromYaml(text, source); },
          "text"_a, "source"_a = "<string>",
          "Parses vehicle YAML text; errors name `source`, the line and the key.")
      .def("to_yaml", &VehicleToYaml,
           "YAML text that reads back to an identical vehicle (shortest round-trip decimals).")
      .def(
          "save",
          [](const Vehicle& v, const fs::path& path) {
            const std::string p = Str(path);
            const std::string ext = path.extension().string();
            if (HasMatExtension(p)) {
              WriteVehicleMat(v, p);
            } else if (ext == ".yaml" || ext == ".yml") {
              ValidateVehicle(v, p);
              const std::string text = VehicleToYaml(v);
              WriteFileAtomically(p, [&](const std::string& tmp) {
                std::FILE* f = std::fopen(tmp.c_str(), "wb");
                const bool ok = f != nullptr && std::fwrite(text.data(), 1, text.size(), f) == text.size();
                if (f != nullptr && std::fclose(f) != 0) Bad(fmt::format("{}: cannot write", p));
                if (!ok) Bad(fmt::format("{}: cannot write", p));
              });
            } else {
              Bad(fmt::format("{}: unknown vehicle format '{}' (expected .yaml, .yml or .mat)", p,
                              ext.empty() ? std::string("no extension") : ext));
            }
          },
          "path"_a,
          "Writes the vehicle (validated first) as YAML (.yaml, .yml) or MAT (.mat, write_vehicle_mat), "
          "atomically.")
      .def(
          "validate", [](const Vehicle& v, const std::string& source) { ValidateVehicle(v, source); },
          "source"_a = "vehicle",
          "InputError naming `source` and the field if the vehicle is inconsistent (M not positive definite, "
          "...).")
      .def("rigid_body_mass", &RigidBodyMass,
           "M_RB of Eq. 1.3 (Fossen 2011 Eq. 3.44), 6x6 [kg, kg m, kg m^2].")
      .def(
          "mass_matrix", [](const Vehicle& v) { return Mat6(RigidBodyMass(v) + v.added_mass); },
          "M = M_RB + M_A (Eq. 1.29), 6x6.")
      .def_property_readonly("thruster_count", &Vehicle::thruster_count, "n, the number of thrusters.")
      .def_readwrite("name", &Vehicle::name, "Vehicle name.")
      .def_readwrite("mass_kg", &Vehicle::mass_kg, "m: rigid-body mass [kg].")
      .def_readwrite("gravity_m_s2", &Vehicle::gravity_m_s2, "g [m/s^2].")
      .def_readwrite("weight_N", &Vehicle::weight_N, "W = m g [N].")
      .def_readwrite("buoyancy_N", &Vehicle::buoyancy_N, "B = rho g V [N].")
      .def_readwrite("thruster_gain", &Vehicle::thruster_gain,
                     "f_T: thrust per command volt [N/V] (Sect. 1.3).")
      .def_property(
          "inertia_kg_m2", [](const Vehicle& v) { return ReadOnly(v.inertia_kg_m2); },
          [](Vehicle& v, const MatX& x) {
            if (x.rows() != 3 || x.cols() != 3)
              Bad(fmt::format("inertia_kg_m2: expected 3x3, got {}x{}", x.rows(), x.cols()));
            v.inertia_kg_m2 = x;
          },
          "I_O: inertia tensor about the body origin as it stands in M_RB, [[Ix, -Ixy, -Ixz], ...] [kg m^2] "
          "(3x3).")
      .def_property(
          "r_g_m", [](const Vehicle& v) { return ReadOnly(v.r_g_m); },
          [](Vehicle& v, const VecX& x) { v.r_g_m = SizedVector(x, 3, "r_g_m"); },
          "r_G: centre of gravity in body axes [m] (3).")
      .def_property(
          "r_b_m", [](const Vehicle& v) { return ReadOnly(v.r_b_m); },
          [](Vehicle& v, const VecX& x) { v.r_b_m = SizedVector(x, 3, "r_b_m"); },
          "r_B: centre of buoyancy in body axes [m] (3); the benchmark's is (0, 0, -0.397).")
      .def_property(
          "added_mass", [](const Vehicle& v) { return ReadOnly(v.added_mass); },
          [](Vehicle& v, const MatX& x) { v.added_mass = Mat6OrDiagonal(x, "added_mass"); },
          "M_A = -[X_udot ...], positive magnitudes [kg, kg m, kg m^2] (6x6; assign 6 numbers for a "
          "diagonal).")
      .def_property(
          "linear_damping", [](const Vehicle& v) { return ReadOnly(v.linear_damping); },
          [](Vehicle& v, const MatX& x) { v.linear_damping = Mat6OrDiagonal(x, "linear_damping"); },
          "D_L = -diag(X_u, ...) [N s/m, N m s/rad] (6x6).")
      .def_property(
          "quadratic_damping", [](const Vehicle& v) { return ReadOnly(v.quadratic_damping); },
          [](Vehicle& v, const MatX& x) { v.quadratic_damping = Mat6OrDiagonal(x, "quadratic_damping"); },
          "D_Q, with D(nu) = D_L + D_Q diag(|nu|) [N s^2/m^2, N m s^2/rad^2] (6x6).")
      .def_property(
          "thruster_matrix", [](const Vehicle& v) { return ReadOnly(MatX(v.thruster_matrix)); },
          [](Vehicle& v, const MatX& x) {
            if (x.rows() != 6 || x.cols() < 1)
              Bad(fmt::format("thruster_matrix: expected 6 x n (n >= 1), got {}x{}", x.rows(), x.cols()));
            v.thruster_matrix = x;
          },
          "T (6 x n): tau = T u, one column per thruster (Eq. 3.8 for the benchmark).")
      .def_property(
          "command_min_V", [](const Vehicle& v) { return ReadOnly(v.command_min_V); },
          [](Vehicle& v, const VecX& x) { v.command_min_V = x; },
          "Lower command limit of each thruster [V] (n).")
      .def_property(
          "command_max_V", [](const Vehicle& v) { return ReadOnly(v.command_max_V); },
          [](Vehicle& v, const VecX& x) { v.command_max_V = x; },
          "Upper command limit of each thruster [V] (n).")
      .def(
          "copy", [](const Vehicle& v) { return v; }, "A deep copy.")
      .def("__copy__", [](const Vehicle& v) { return v; })
      .def(
          "__deepcopy__", [](const Vehicle& v, const py::dict&) { return v; }, "memo"_a)
      .def(
          "__eq__",
          [](const Vehicle& a, const Vehicle& b) {
            // Exact: a MAT or YAML round trip must give the same doubles, not nearly the same.
            return a.name == b.name && a.mass_kg == b.mass_kg && a.gravity_m_s2 == b.gravity_m_s2 &&
                   a.weight_N == b.weight_N && a.buoyancy_N == b.buoyancy_N &&
                   a.inertia_kg_m2 == b.inertia_kg_m2 && a.r_g_m == b.r_g_m && a.r_b_m == b.r_b_m &&
                   a.added_mass == b.added_mass && a.linear_damping == b.linear_damping &&
                   a.quadratic_damping == b.quadratic_damping &&
                   a.thruster_matrix.cols() == b.thruster_matrix.cols() &&
                   a.thruster_matrix == b.thruster_matrix && a.thruster_gain == b.thruster_gain &&
                   a.command_min_V.size() == b.command_min_V.size() && a.command_min_V == b.command_min_V &&
                   a.command_max_V.size() == b.command_max_V.size() && a.command_max_V == b.command_max_V;
          },
          py::is_operator(), "Exact equality of every field.")
      .def("__repr__",
           [](const Vehicle& v) {
             return fmt::format("<rovbench.Vehicle '{}': {:g} kg, {} thrusters>", v.name, v.mass_kg,
                                v.thruster_count());
           })
      .def(py::pickle(
          [](const Vehicle& v) {
            return py::make_tuple(v.name, v.mass_kg, v.gravity_m_s2, v.weight_N, v.buoyancy_N,
                                  MatX(v.inertia_kg_m2), VecX(v.r_g_m), VecX(v.r_b_m), MatX(v.added_mass),
                                  MatX(v.linear_damping), MatX(v.quadratic_damping), MatX(v.thruster_matrix),
                                  v.thruster_gain, v.command_min_V, v.command_max_V);
          },
          [](const py::tuple& t) {
            if (t.size() != 15) throw std::runtime_error("Vehicle: bad pickle state");
            Vehicle v;
            v.name = t[0].cast<std::string>();
            v.mass_kg = t[1].cast<double>();
            v.gravity_m_s2 = t[2].cast<double>();
            v.weight_N = t[3].cast<double>();
            v.buoyancy_N = t[4].cast<double>();
            v.inertia_kg_m2 = t[5].cast<MatX>();
            v.r_g_m = t[6].cast<VecX>();
            v.r_b_m = t[7].cast<VecX>();
            v.added_mass = t[8].cast<MatX>();
            v.linear_damping = t[9].cast<MatX>();
            v.quadratic_damping = t[10].cast<MatX>();
            v.thruster_matrix = t[11].cast<MatX>();
            v.thruster_gain = t[12].cast<double>();
            v.command_min_V = t[13].cast<VecX>();
            v.command_max_V = t[14].cast<VecX>();
            return v;
          }));
}

}  // namespace rovbench::python
