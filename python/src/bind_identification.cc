// Identification (book Chapter 3): the estimators (least squares, the heave and yaw regressions,
// drag laws, free decay) on arrays, and the book's experiments simulated on a vehicle.
#include <fmt/format.h>

#include <cstdint>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include "bindings.h"
#include "convert.h"
#include "rovbench/app/requests.h"
#include "rovbench/identification/experiments.h"
#include "rovbench/identification/free_decay.h"
#include "rovbench/identification/least_squares.h"
#include "rovbench/identification/methods.h"

namespace rovbench::python {

using namespace pybind11::literals;

namespace {

py::dict LeastSquaresDict(const LeastSquaresFit& f) {
  py::dict d;
  d["theta"] = ReadOnly(f.theta);
  d["covariance"] = ReadOnly(f.covariance);
  d["std_dev"] = ReadOnly(f.std_dev);
  d["residuals"] = ReadOnly(f.residuals);
  d["rss"] = f.rss;
  d["sigma2"] = f.sigma2;
  d["r_squared"] = f.r_squared;
  d["r_squared_origin"] = f.r_squared_origin;
  d["rows"] = f.rows;
  d["params"] = f.params;
  return d;
}

py::dict DragDict(const DragFit& f) {
  py::dict d;
  d["quadratic"] = f.quadratic;
  d["linear"] = f.linear;
  d["quadratic_sd"] = f.quadratic_sd;
  d["linear_sd"] = f.linear_sd;
  d["r_squared"] = f.r_squared;
  d["r_squared_origin"] = f.r_squared_origin;
  d["fit"] = LeastSquaresDict(f.fit);
  return d;
}

py::dict ExperimentDict(const Experiment& e) {
  py::dict channels, units;
  for (int c = 0; c < e.data.channel_count(); ++c) {
    channels[py::str(e.data.channels[static_cast<size_t>(c)])] =
        ReadOnly(VecX(e.data.values.row(c).transpose()));
    units[py::str(e.data.channels[static_cast<size_t>(c)])] = e.data.units[static_cast<size_t>(c)];
  }
  py::dict d;
  d["name"] = e.name;
  d["t"] = ReadOnly(e.data.t);
  d["commands"] = Rows(e.data.commands);
  d["channels"] = channels;
  d["units"] = units;
  d["truth"] = SimulationDict(e.truth);
  return d;
}

// The experiments' sensors: noise 'none' or 'book' (ParseSensorNoise at the book's levels).
ExperimentSetup NoiseArg(const std::string& noise, const std::string& what) {
  ExperimentSetup setup;
  setup.sensors = ParseSensorNoise(noise, 1.0, what);
  return setup;
}

}  // namespace

void BindIdentification(py::module_& m) {
  m.def(
      "least_squares", [](const MatX& H, const VecX& y) { return LeastSquaresDict(LeastSquares(H, y)); },
      "H"_a, "y"_a,
      "Batch least squares theta = argmin ||y - H theta|| (Eq. 3.19) by column-scaled pivoted QR: {theta, "
      "covariance sigma^2 (H'H)^-1, std_dev, residuals, rss, sigma2, r_squared, r_squared_origin, rows, "
      "params}. InputError for a rank-deficient H (the rank is given), N <= p, non-finite data.");
  m.def(
      "identify_heave",
      [](const VecX& w, const VecX& w_dot, const VecX& thrust, double mass_kg, bool quadratic,
         const std::optional<double>& rls_lambda) {
        HeaveOptions options;
        options.mass = mass_kg;
        options.quadratic = quadratic;
        HeaveEstimate e;
        if (rls_lambda) {
          RlsOptions rls;
          rls.lambda = *rls_lambda;
          e = IdentifyHeaveRls(w, w_dot, thrust, options, rls);
        } else {
          e = IdentifyHeaveBatch(w, w_dot, thrust, options);
        }
        return py::dict("theta"_a = ReadOnly(e.theta), "covariance"_a = ReadOnly(e.covariance),
                        "alpha"_a = e.alpha, "beta"_a = e.beta, "gamma"_a = e.gamma,
                        "added_mass"_a = e.added_mass, "linear_damping"_a = e.linear_damping,
                        "quadratic_damping"_a = e.quadratic_damping, "added_mass_sd"_a = e.added_mass_sd,
                        "linear_damping_sd"_a = e.linear_damping_sd,
                        "quadratic_damping_sd"_a = e.quadratic_damping_sd);
      },
      "w"_a, "w_dot"_a, "thrust"_a, "mass_kg"_a = 75.0, "quadratic"_a = false, "rls_lambda"_a = py::none(),
      "Heave test (Sect. 3.6.4.1, Eqs. 3.14-3.23): from the heave velocity w [m/s], its rate w_dot [m/s^2] "
      "and the total heave thrust [N] (one entry per sample), the regression w_dot = alpha Z - beta w [- "
      "gamma |w| w]. Batch least squares, or RLS with forgetting factor rls_lambda in (0, 1]. Returns "
      "{added_mass A33 [kg], linear_damping D_L33 [N s/m], quadratic_damping D_Q33 [N s^2/m^2] (NaN unless "
      "quadratic), their _sd (NaN for RLS), alpha [1/kg], beta [1/s], gamma [1/m], theta, covariance}.");
  m.def(
      "fit_drag",
      [](const VecX& speed, const VecX& force, bool linear) {
        return DragDict(linear ? FitDragQuadraticLinear(speed, force) : FitDragQuadratic(speed, force));
      },
      "speed"_a, "force"_a, "linear"_a = true,
      "Drag law through the origin from a CFD table (Sect. 3.6.2, Figs. 3.9-3.10): F = quadratic |v| v + "
      "linear v (linear=False: quadratic only). Speeds [m/s or rad/s], forces [N or N m]. Returns "
      "{quadratic, linear, quadratic_sd, linear_sd, r_squared, r_squared_origin, fit}.");
  m.def(
      "fit_yaw_steady_state",
      [](const VecX& rate, const VecX& moment) { return DragDict(FitYawSteadyState(rate, moment)); },
      "rate"_a, "moment"_a,
      "Eq. 3.26 from steady (r [rad/s], N [N m]) pairs (Figs. 3.22-3.23): N = N_|r|r |r| r + N_r r; the book "
      "gets 5.4815 and 4.6114. Returns fit_drag's dict (quadratic = N_|r|r, linear = N_r).");
  m.def(
      "fit_yaw_model",
      [](const VecX& rate, const VecX& rate_dot, const VecX& moment) {
        const YawFit f = FitYawModel(rate, rate_dot, moment);
        return py::dict("inertia"_a = f.model.inertia, "quadratic"_a = f.model.quadratic,
                        "linear"_a = f.model.linear, "fit"_a = LeastSquaresDict(f.fit));
      },
      "rate"_a, "rate_dot"_a, "moment"_a,
      "All three yaw coefficients of Eq. 3.24 from one record: N = N_rdot r_dot + N_|r|r |r| r + N_r r (r "
      "[rad/s], r_dot [rad/s^2], N [N m]): {inertia [kg m^2], quadratic [N m s^2/rad^2], linear [N m s/rad], "
      "fit}.");
  m.def(
      "fit_free_decay",
      [](const VecX& t, const VecX& x, double inertia, double stiffness, double added_mass,
         double linear_damping, double quadratic_damping, bool fit_linear, bool fit_quadratic) {
        const FreeDecayRig rig{inertia, stiffness};
        FreeDecayGuess guess;
        guess.added_mass = added_mass;
        guess.linear_damping = linear_damping;
        guess.quadratic_damping = quadratic_damping;
        guess.fit_linear = fit_linear;
        guess.fit_quadratic = fit_quadratic;
        FreeDecayEstimate e;
        {
          py::gil_scoped_release release;
          e = FitFreeDecay(t, x, rig, guess);
        }
        return py::dict("added_mass"_a = e.added_mass, "linear_damping"_a = e.linear_damping,
                        "quadratic_damping"_a = e.quadratic_damping, "x0"_a = e.x0, "v0"_a = e.v0,
                        "added_mass_std"_a = e.added_mass_std, "linear_damping_std"_a = e.linear_damping_std,
                        "quadratic_damping_std"_a = e.quadratic_damping_std,
                        "rms_residual"_a = e.rms_residual, "iterations"_a = e.iterations,
                        "status"_a = e.status, "predicted"_a = ReadOnly(e.predicted));
      },
      "t"_a, "x"_a, "inertia"_a, "stiffness"_a = 0.0, "added_mass"_a = 0.0, "linear_damping"_a = 1.0,
      "quadratic_damping"_a = 1.0, "fit_linear"_a = true, "fit_quadratic"_a = true,
      "Free-decay fit (Sects. 3.2-3.3, Eqs. 3.4-3.5): (m + m_a) x'' + D_L x' + D_Q |x'| x' + k x = 0 fitted "
      "to x(t) [m or rad] by Levenberg-Marquardt on the simulated response. inertia m [kg, kg m^2] and "
      "stiffness k [N/m, N m/rad] are known (k = 0 holds the added mass at its guess); the other values are "
      "starting guesses. Returns the estimates with standard deviations, the fitted x0, v0, rms_residual, "
      "iterations, status, predicted x. Releases the GIL.");
  m.def("differentiate", &Differentiate, "x"_a, "dt"_a,
        "dx/dt of a uniformly sampled signal (period dt [s]): central differences inside, second-order "
        "one-sided at the ends.");

  m.def(
      "heave_step_experiment",
      [](const py::object& vehicle_arg, double total_force_N, double stop_depth_m, double duration_s,
         const std::string& noise, std::uint64_t seed) {
        const Model model = ModelArg(vehicle_arg);
        HeaveStepOptions o;
        o.total_force_N = total_force_N;
        o.stop_depth_m = stop_depth_m;
        o.duration_s = duration_s;
        const ExperimentSetup setup = NoiseArg(noise, "heave_step_experiment: noise");
        std::mt19937_64 rng(seed);
        Experiment e;
        {
          py::gil_scoped_release release;
          e = HeaveStep(model, o, setup, rng);
        }
        return ExperimentDict(e);
      },
      "vehicle"_a = py::none(), "total_force_N"_a = 10.0, "stop_depth_m"_a = 1.0, "duration_s"_a = 60.0,
      "noise"_a = "none", "seed"_a = 1,
      "The book's heave step (Sect. 3.6.4.1) simulated on the vehicle: T3 = T4 giving total_force_N [N] "
      "down, from rest until z >= stop_depth_m [m] or duration_s [s], sensors at 100 Hz (noise 'none' or "
      "'book': NoisyBookSensors, seeded). Returns {name, t (N,), commands (N x n) [V], channels {u, v, w, p, "
      "q, r, phi, theta, psi, ax, ay, az, pdot, qdot, rdot, z: (N,)}, units {channel: unit}, truth: "
      "simulate's dict}.");
  m.def(
      "yaw_constant_experiment",
      [](const py::object& vehicle_arg, const std::vector<double>& commands_V, double duration_s,
         const std::string& noise, std::uint64_t seed) {
        const Model model = ModelArg(vehicle_arg);
        YawConstantOptions o;
        o.commands_V = commands_V;
        o.duration_s = duration_s;
        const ExperimentSetup setup = NoiseArg(noise, "yaw_constant_experiment: noise");
        std::mt19937_64 rng(seed);
        std::vector<Experiment> runs;
        {
          py::gil_scoped_release release;
          runs = YawConstant(model, o, setup, rng);
        }
        py::list out;
        for (const Experiment& e : runs) out.append(ExperimentDict(e));
        return out;
      },
      "vehicle"_a = py::none(), "commands_V"_a = std::vector<double>{1.3, 1.5, 1.7, 1.9, 2.1, 2.3, 2.5, 2.7},
      "duration_s"_a = 30.0, "noise"_a = "none", "seed"_a = 1,
      "The constant-yaw tests of Sect. 3.6.4.2 (Fig. 3.22): one run per command [V] on the yaw pattern (T1, "
      "T2, T5, T6), each from rest for duration_s [s]. A list of heave_step_experiment-like dicts.");
  m.def(
      "free_decay_experiment",
      [](const py::object& vehicle_arg, int dof, double initial_velocity, double initial_displacement,
         double duration_s, const std::string& noise, std::uint64_t seed) {
        const Model model = ModelArg(vehicle_arg);
        FreeDecayOptions o;
        o.dof = dof;
        o.initial_velocity = initial_velocity;
        o.initial_displacement = initial_displacement;
        o.duration_s = duration_s;
        const ExperimentSetup setup = NoiseArg(noise, "free_decay_experiment: noise");
        std::mt19937_64 rng(seed);
        Experiment e;
        {
          py::gil_scoped_release release;
          e = FreeDecay(model, o, setup, rng);
        }
        return ExperimentDict(e);
      },
      "vehicle"_a = py::none(), "dof"_a = 2, "initial_velocity"_a = 0.3, "initial_displacement"_a = 0.0,
      "duration_s"_a = 30.0, "noise"_a = "none", "seed"_a = 1,
      "Free decay (Sects. 3.2-3.3): commands zero, released with nu(dof) = initial_velocity [m/s, rad/s] and "
      "eta(dof) = initial_displacement [m, rad] (dof 0..5: surge .. yaw). Dict as heave_step_experiment.");
}

}  // namespace rovbench::python
