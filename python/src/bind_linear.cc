// rovbench.StateSpace (linear models and their analysis: modes, zeros, ranks, frequency and time
// responses, MAT files) and the functions that make one from the nonlinear model: linearize, the
// book's frozen-coefficient models; and state_derivative, the right-hand side itself.
#include <fmt/format.h>

#include <complex>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "bindings.h"
#include "convert.h"
#include "rovbench/analysis/frequency.h"
#include "rovbench/analysis/linearize.h"
#include "rovbench/analysis/properties.h"
#include "rovbench/analysis/state_space.h"
#include "rovbench/analysis/time_response.h"
#include "rovbench/app/requests.h"
#include "rovbench/common/errors.h"
#include "rovbench/io/mat_interchange.h"
#include "rovbench/model/dynamics.h"
#include "rovbench/model/reduced_models.h"

namespace rovbench::python {

using namespace pybind11::literals;
namespace fs = std::filesystem;

namespace {

std::vector<std::string> DefaultNames(const char* prefix, Eigen::Index n) {
  std::vector<std::string> names;
  for (Eigen::Index i = 0; i < n; ++i) names.push_back(fmt::format("{}{}", prefix, i + 1));
  return names;
}

py::dict RankDict(const RankResult& r) {
  py::dict d;
  d["rank"] = r.rank;
  d["full"] = r.full;
  d["tolerance"] = r.tolerance;
  d["singular_values"] = ReadOnly(r.singular_values);
  return d;
}

StateSpace MakeStateSpace(const MatX& A, const MatX& B, const std::optional<MatX>& C,
                          const std::optional<MatX>& D, const std::optional<std::vector<std::string>>& states,
                          const std::optional<std::vector<std::string>>& inputs,
                          const std::optional<std::vector<std::string>>& outputs, double sample_time_s) {
  StateSpace ss;
  ss.A = A;
  ss.B = B;
  ss.C = C ? *C : MatX(MatX::Identity(A.rows(), A.rows()));
  ss.D = D ? *D : MatX(MatX::Zero(ss.C.rows(), B.cols()));
  ss.states = states ? *states : DefaultNames("x", A.rows());
  ss.inputs = inputs ? *inputs : DefaultNames("u", B.cols());
  ss.outputs = outputs ? *outputs : DefaultNames("y", ss.C.rows());
  ss.sample_time_s = sample_time_s;
  ValidateStateSpace(ss, "StateSpace");
  return ss;
}

void BindStateSpaceClass(py::module_& m) {
  py::class_<StateSpace> cls(m, "StateSpace", R"doc(
A linear time-invariant model x_dot = A x + B u, y = C x + D u (discrete x[k+1] = A x[k] + B u[k]
when sample_time_s > 0) with named states, inputs and outputs (analysis/state_space.h).
StateSpace(A, B, C=I, D=0, states=x1.., inputs=u1.., outputs=y1.., sample_time_s=0).
)doc");
  cls.def(py::init(&MakeStateSpace), "A"_a, "B"_a, "C"_a = py::none(), "D"_a = py::none(),
          "states"_a = py::none(), "inputs"_a = py::none(), "outputs"_a = py::none(), "sample_time_s"_a = 0.0)
      .def_property_readonly(
          "A", [](const StateSpace& s) { return ReadOnly(s.A); }, "State matrix (n x n).")
      .def_property_readonly(
          "B", [](const StateSpace& s) { return ReadOnly(s.B); }, "Input matrix (n x m).")
      .def_property_readonly(
          "C", [](const StateSpace& s) { return ReadOnly(s.C); }, "Output matrix (p x n).")
      .def_property_readonly(
          "D", [](const StateSpace& s) { return ReadOnly(s.D); }, "Feedthrough (p x m).")
      .def_readonly("states", &StateSpace::states, "State names (n).")
      .def_readonly("inputs", &StateSpace::inputs, "Input names (m), e.g. u1..u6 for thruster commands [V].")
      .def_readonly("outputs", &StateSpace::outputs, "Output names (p).")
      .def_readonly("sample_time_s", &StateSpace::sample_time_s,
                    "0: continuous time; > 0: discrete, period [s].")
      .def_property_readonly("state_count", &StateSpace::state_count)
      .def_property_readonly("input_count", &StateSpace::input_count)
      .def_property_readonly("output_count", &StateSpace::output_count)
      .def(
          "poles",
          [](const StateSpace& s) {
            std::vector<std::complex<double>> z;
            for (const Mode& mode : AnalyzeModes(s.A).modes) z.push_back(mode.eigenvalue);
            return ComplexArray(z);
          },
          "Eigenvalues of A [1/s] (complex, sorted by real part, then imaginary part).")
      .def(
          "modes",
          [](const StateSpace& s, double tol) {
            const ModalAnalysis a = AnalyzeModes(s.A, tol);
            py::list modes;
            for (const Mode& mode : a.modes) {
              modes.append(py::dict("eigenvalue"_a = mode.eigenvalue,
                                    "natural_frequency_rad_s"_a = mode.natural_frequency_rad_s,
                                    "damping_ratio"_a = mode.damping_ratio,
                                    "time_constant_s"_a = mode.time_constant_s));
            }
            return py::dict("modes"_a = modes, "stability"_a = StabilityName(a.stability),
                            "verdict"_a = a.verdict);
          },
          "tol"_a = 1e-9,
          "Modal analysis (the book's eig, Sect. 4.1): {'modes': [{eigenvalue, natural_frequency_rad_s, "
          "damping_ratio, time_constant_s}], 'stability': 'asymptotically stable' | 'marginally stable' | "
          "'unstable', 'verdict': one sentence}. An eigenvalue within tol (relative) of the imaginary axis "
          "is on it.")
      .def(
          "transmission_zeros", [](const StateSpace& s) { return ComplexArray(TransmissionZeros(s)); },
          "Transmission zeros (MATLAB's tzero; SLICOT AB08ND), complex.")
      .def(
          "controllability",
          [](const StateSpace& s, double tol) { return RankDict(ControllabilityRank(s.A, s.B, tol)); },
          "tol"_a = 1e-10,
          "Rank of [B AB ... A^(n-1)B] by SVD with relative tolerance tol: {rank, full (= n), tolerance, "
          "singular_values}. Controllable when rank == full.")
      .def(
          "observability",
          [](const StateSpace& s, double tol) { return RankDict(ObservabilityRank(s.A, s.C, tol)); },
          "tol"_a = 1e-10, "Rank of [C; CA; ...; CA^(n-1)], as controllability().")
      .def(
          "pbh_test",
          [](const StateSpace& s, double tol) {
            py::list out;
            for (const PbhResult& r : PbhTest(s.A, s.B, s.C, tol)) {
              out.append(py::dict("eigenvalue"_a = r.eigenvalue,
                                  "controllability_rank"_a = r.controllability_rank,
                                  "observability_rank"_a = r.observability_rank,
                                  "controllable"_a = r.controllable, "observable"_a = r.observable));
            }
            return out;
          },
          "tol"_a = 1e-10, "Popov-Belevitch-Hautus test at every eigenvalue of A: a list of dicts.")
      .def(
          "condition_number", [](const StateSpace& s) { return ConditionNumber(s.A); },
          "2-norm condition number of A (inf when singular; docs/model.md, erratum 9).")
      .def(
          "frequency_response",
          [](const StateSpace& s, const VecX& w) {
            ValidateFrequencyGrid(w, "frequency_response: w_rad_s");
            const std::vector<MatXc> g = FrequencyResponse(s, w);
            py::array_t<std::complex<double>> a({static_cast<py::ssize_t>(g.size()),
                                                 static_cast<py::ssize_t>(s.output_count()),
                                                 static_cast<py::ssize_t>(s.input_count())});
            auto out = a.mutable_unchecked<3>();
            for (size_t k = 0; k < g.size(); ++k) {
              for (Eigen::Index i = 0; i < g[k].rows(); ++i) {
                for (Eigen::Index j = 0; j < g[k].cols(); ++j)
                  out(static_cast<py::ssize_t>(k), i, j) = g[k](i, j);
              }
            }
            return a;
          },
          "w_rad_s"_a,
          "G(jw) = C (jwI - A)^-1 B + D at each frequency [rad/s] (positive, increasing): complex array N x "
          "p x m. Continuous-time models; RunError for a frequency on a pole.")
      .def(
          "singular_values",
          [](const StateSpace& s, const VecX& w) {
            ValidateFrequencyGrid(w, "singular_values: w_rad_s");
            const SigmaResult r = SingularValuesOverFrequency(s, w);
            return py::dict("w_rad_s"_a = ReadOnly(r.w_rad_s), "singular_values"_a = Rows(r.singular_values),
                            "condition_number"_a = ReadOnly(r.condition_number));
          },
          "w_rad_s"_a,
          "Singular values of G(jw) (N x min(p, m), descending in each row) and their ratio max/min over "
          "frequency (Fig. 4.18).")
      .def(
          "transfer_function",
          [](const StateSpace& s) {
            const TransferFunction tf = ToTransferFunction(s);
            const auto n1 = static_cast<py::ssize_t>(tf.den.size());
            py::array_t<double> num(
                {static_cast<py::ssize_t>(s.output_count()), static_cast<py::ssize_t>(s.input_count()), n1});
            auto out = num.mutable_unchecked<3>();
            for (py::ssize_t i = 0; i < s.output_count(); ++i) {
              for (py::ssize_t j = 0; j < s.input_count(); ++j) {
                for (py::ssize_t k = 0; k < n1; ++k)
                  out(i, j, k) = tf.num[static_cast<size_t>(i)][static_cast<size_t>(j)](k);
              }
            }
            return py::dict("num"_a = num, "den"_a = ReadOnly(tf.den));
          },
          "As MATLAB's ss2tf: {'num': p x m x (n+1), 'den': n+1}, highest power first, G_ij(s) = num[i, "
          "j](s) / den(s).")
      .def(
          "discretize", [](const StateSpace& s, double Ts) { return DiscretizeZoh(s, Ts); },
          "sample_time_s"_a, "Zero-order-hold discretisation with period Ts [s].")
      .def(
          "minimal_realization", [](const StateSpace& s, double tol) { return MinimalRealization(s, tol); },
          "tol"_a = 0.0, "Uncontrollable and unobservable modes removed (SLICOT TB01PD; tol 0: sqrt(eps)).")
      .def(
          "response",
          [](const StateSpace& s, const VecX& t, const VecX& u, const std::optional<VecX>& x0,
             const std::optional<VecX>& affine) {
            const VecX x =
                x0 ? SizedVector(*x0, s.state_count(), "response: x0") : VecX(VecX::Zero(s.state_count()));
            const VecX c = affine ? SizedVector(*affine, s.state_count(), "response: affine")
                                  : VecX(VecX::Zero(s.state_count()));
            return Rows(LinearStateResponse(s, x, SizedVector(u, s.input_count(), "response: u"), c, t));
          },
          "t"_a, "u"_a, "x0"_a = py::none(), "affine"_a = py::none(),
          "Exact state response of x_dot = A x + B u + affine to a constant input u from x0 (default 0) at "
          "the times t [s]: N x n (matrix exponential, no integration error).")
      .def(
          "save_mat", [](const StateSpace& s, const fs::path& path) { WriteStateSpaceMat(s, Str(path)); },
          "path"_a, "Writes A, B, C, D, Ts and StateName/InputName/OutputName (write_state_space_mat).")
      .def_static(
          "load_mat", [](const fs::path& path) { return ReadStateSpaceMat(Str(path)); }, "path"_a,
          "Reads a MAT file with A, B, C, D (read_state_space_mat).")
      .def("__repr__",
           [](const StateSpace& s) {
             return fmt::format(
                 "<rovbench.StateSpace: {} states, {} inputs, {} outputs, {}>", s.state_count(),
                 s.input_count(), s.output_count(),
                 s.sample_time_s > 0 ? fmt::format("Ts = {:g} s", s.sample_time_s) : "continuous");
           })
      .def(py::pickle(
          [](const StateSpace& s) {
            return py::make_tuple(s.A, s.B, s.C, s.D, s.states, s.inputs, s.outputs, s.sample_time_s);
          },
          [](const py::tuple& t) {
            if (t.size() != 8) throw std::runtime_error("StateSpace: bad pickle state");
            return MakeStateSpace(t[0].cast<MatX>(), t[1].cast<MatX>(), t[2].cast<MatX>(), t[3].cast<MatX>(),
                                  t[4].cast<std::vector<std::string>>(),
                                  t[5].cast<std::vector<std::string>>(),
                                  t[6].cast<std::vector<std::string>>(), t[7].cast<double>());
          }));
}

}  // namespace

void BindLinear(py::module_& m) {
  BindStateSpaceClass(m);

  m.def(
      "linearize",
      [](const py::object& vehicle_arg, const std::optional<VecX>& x0, const std::optional<VecX>& u0,
         const std::optional<VecX>& current_ned_m_s, const std::optional<std::string>& plane) {
        const Model model = ModelArg(vehicle_arg);
        const int n = model.vehicle.thruster_count();
        const Vec12 x = x0 ? Vec12(SizedVector(*x0, 12, "linearize: x0")) : Vec12(Vec12::Zero());
        const VecX u =
            u0 ? SizedVector(*u0, n, "linearize: u0 (one command per thruster)") : VecX(VecX::Zero(n));
        if (!plane) {
          const Vec3 c = current_ned_m_s
                             ? Vec3(SizedVector(*current_ned_m_s, 3, "linearize: current_ned_m_s"))
                             : Vec3(Vec3::Zero());
          return LinearizeFull(model, x, u, c);
        }
        if (current_ned_m_s) Bad("linearize: current_ned_m_s applies to the full model only (plane=None)");
        const ReducedModel rm = MakeReducedModel(model, ParsePlane(*plane));
        return LinearizeReduced(rm, RestrictState(rm, x), u);
      },
      "vehicle"_a = py::none(), "x0"_a = py::none(), "u0"_a = py::none(), "current_ned_m_s"_a = py::none(),
      "plane"_a = py::none(),
      "Exact linearisation A = df/dx, B = df/du (automatic differentiation) about the state x0 (12: [m, rad, "
      "m/s, rad/s], default rest) and commands u0 [V] (default 0), saturation ignored. plane=None: the full "
      "model (states x..r, inputs u1..un, C = I, D = 0), optionally in a current [m/s, NED]; "
      "plane='station-keeping', 'horizontal' or 'vertical': that reduced model (Sects. 1.5-1.6) about the "
      "in-plane part of x0.");
  m.def(
      "state_derivative",
      [](const py::object& vehicle_arg, const VecX& x, const std::optional<VecX>& u,
         const std::optional<VecX>& current_ned_m_s) {
        const Model model = ModelArg(vehicle_arg);
        const int n = model.vehicle.thruster_count();
        const Vec12 state = SizedVector(x, 12, "state_derivative: x");
        const VecX commands =
            u ? SizedVector(*u, n, "state_derivative: u (one command per thruster)") : VecX(VecX::Zero(n));
        const Vec3 c = current_ned_m_s
                           ? Vec3(SizedVector(*current_ned_m_s, 3, "state_derivative: current_ned_m_s"))
                           : Vec3(Vec3::Zero());
        VecX saturated;
        const Vec6 tau = ThrusterWrench(model, commands, &saturated);
        return VecX(StateDerivative<double>(model, state, tau, c));
      },
      "vehicle"_a, "x"_a, "u"_a = py::none(), "current_ned_m_s"_a = py::none(),
      "The right-hand side x_dot = f(x, u) of the full model (Eqs. 1.43-1.45) that simulate integrates: x "
      "(12) [m, rad, m/s, rad/s], u thruster commands [V] (saturated, times f_T, through T), current [m/s, "
      "NED]. Returns 12 values [m/s, rad/s, m/s^2, rad/s^2]. No Euler-singularity check.");
  m.def(
      "book_linear_model",
      [](const py::object& vehicle_arg, int states, const std::string& plane, double u_o, double v_o,
         double w_o, double r_o, double psi_o) {
        const Model model = ModelArg(vehicle_arg);
        const BookPlane p = ParseBookPlane(plane, "book_linear_model");
        const BookOperatingPoint op{u_o, v_o, w_o, r_o, psi_o};
        if (states == 6) return BookVelocityModel(model, p, op);
        if (states == 12) return BookPlaneModel(model, p, op);
        Bad(fmt::format("book_linear_model: states {} (expected 6 or 12)", states));
      },
      "vehicle"_a = py::none(), "states"_a = 6, "plane"_a = "vertical", "u_o"_a = 0.0, "v_o"_a = 0.0,
      "w_o"_a = 0.0, "r_o"_a = 0.0, "psi_o"_a = 0.0,
      "The book's frozen-coefficient linear model (erratum 5): states=6, the velocity model of Eqs. 4.1-4.2, "
      "A = -M^-1 (C(nu_o) + D_L), B = M^-1 T F_T; states=12, Eqs. 1.101-1.102 with x = [nu; eta]. Coriolis "
      "frozen on the vertical (Eq. 1.98: u_o, w_o) or horizontal (Eq. 1.103: u_o, v_o, r_o) plane; operating "
      "point [m/s, rad/s, rad]. Sect. 4.1 uses u_o = 0.001, w_o = 0.05, psi_o = pi/2.");
}

}  // namespace rovbench::python
