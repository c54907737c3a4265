#include "rovbench/report/analysis_report.h"

#include <fmt/format.h>
#include <cmath>
#include <nlohmann/json.hpp>

namespace rovbench {

namespace {

using nlohmann::json;

json Rows(const MatX& m) {
  json rows = json::array();
  for (Eigen::Index i = 0; i < m.rows(); ++i) {
    json r = json::array();
    for (Eigen::Index j = 0; j < m.cols(); ++j) r.push_back(m(i, j));
    rows.push_back(r);
  }
  return rows;
}

json List(const VecX& v) { return json(std::vector<double>(v.data(), v.data() + v.size())); }

json Complexes(const std::vector<std::complex<double>>& z) {
  json out = json::array();
  for (const auto& c : z) out.push_back({c.real(), c.imag()});
  return out;
}

// JSON has no infinity: an infinite value is null.
json Number(double x) { return std::isfinite(x) ? json(x) : json(nullptr); }

std::string Complex(std::complex<double> z) {
  if (z.imag() == 0.0) return fmt::format("{:.6g}", z.real());
  return fmt::format("{:.6g} {} {:.6g}i", z.real(), z.imag() < 0 ? "-" : "+", std::abs(z.imag()));
}

std::string Matrix(const MatX& m, const std::vector<std::string>& rows,
                   const std::vector<std::string>& cols) {
  std::string s = fmt::format("{:>8}", "");
  for (const auto& c : cols) s += fmt::format(" {:>11}", c);
  s += "\n";
  for (Eigen::Index i = 0; i < m.rows(); ++i) {
    s += fmt::format("{:>8}", rows[static_cast<std::size_t>(i)]);
    for (Eigen::Index j = 0; j < m.cols(); ++j) s += fmt::format(" {:>11.4e}", m(i, j));
    s += "\n";
  }
  return s;
}

std::string Join(const std::vector<std::string>& v) {
  std::string s;
  for (const auto& x : v) s += (s.empty() ? "" : ", ") + x;
  return s;
}

std::string Pairing(const Scaling& sc, const LinearAnalysis& a) {
  std::string s;
  for (std::size_t i = 0; i < sc.pairing.size(); ++i) {
    s += fmt::format("{}{}<-{}", i ? ", " : "", a.model.outputs[i],
                     a.model.inputs[static_cast<std::size_t>(sc.pairing[i])]);
  }
  return s;
}

}  // namespace

std::string ReportJson(const LinearAnalysis& a) {
  json j;
  j["description"] = a.description;
  j["notes"] = a.notes;
  j["states"] = a.model.states;
  j["inputs"] = a.model.inputs;
  j["outputs"] = a.model.outputs;
  j["A"] = Rows(a.model.A);
  j["B"] = Rows(a.model.B);
  j["C"] = Rows(a.model.C);
  j["D"] = Rows(a.model.D);
  std::vector<std::complex<double>> ev;
  json modes = json::array();
  for (const Mode& m : a.modes.modes) {
    ev.push_back(m.eigenvalue);
    modes.push_back({{"eigenvalue", {m.eigenvalue.real(), m.eigenvalue.imag()}},
                     {"natural_frequency_rad_s", m.natural_frequency_rad_s},
                     {"damping_ratio", m.damping_ratio},
                     {"time_constant_s", Number(m.time_constant_s)}});
  }
  j["eigenvalues"] = Complexes(ev);
  j["modes"] = modes;
  j["stability"] = StabilityName(a.modes.stability);
  j["stability_verdict"] = a.modes.verdict;
  j["transmission_zeros"] = Complexes(a.transmission_zeros);
  j["controllability_rank"] = a.controllability.rank;
  j["observability_rank"] = a.observability.rank;
  j["rank_tolerance"] = a.controllability.tolerance;
  json pbh = json::array();
  for (const PbhResult& p : a.pbh) {
    pbh.push_back({{"eigenvalue", {p.eigenvalue.real(), p.eigenvalue.imag()}},
                   {"controllable", p.controllable},
                   {"observable", p.observable}});
  }
  j["pbh"] = pbh;
  j["condition_number"] = Number(a.condition_number);
  j["minimal_order"] = a.minimal_order;
  json num = json::array();
  for (const auto& row : a.transfer_function.num) {
    json r = json::array();
    for (const VecX& c : row) r.push_back(List(c));
    num.push_back(r);
  }
  j["transfer_function"] = {{"den", List(a.transfer_function.den)}, {"num", num}};
  if (a.square) {
    if (a.dominance_available) {
      j["dominance"] = {{"row_norm", a.dominance.row_norm}, {"col_norm", a.dominance.col_norm}};
    }
    j["condition_number_peak"] = {{"w_rad_s", a.sigma_peak_w_rad_s}, {"value", a.sigma_peak_condition}};
    json sc = json::array();
    for (const Scaling& s : a.scalings) {
      sc.push_back({{"method", ScalingName(s.method)},
                    {"w_rad_s", s.w_rad_s},
                    {"pre", List(s.pre)},
                    {"post", List(s.post)},
                    {"pairing", s.pairing},
                    {"row_dominance_before", s.row_dominance_before},
                    {"row_dominance_after", s.row_dominance_after},
                    {"col_dominance_before", s.col_dominance_before},
                    {"col_dominance_after", s.col_dominance_after},
                    {"measure_before", s.measure_before},
                    {"measure_after", s.measure_after}});
    }
    j["scalings"] = sc;
  }
  return j.dump(2) + "\n";
}

std::string ReportText(const LinearAnalysis& a) {
  const StateSpace& m = a.model;
  std::string s = fmt::format("{}\n", a.description);
  s += fmt::format("states  ({}): {}\ninputs  ({}): {}\noutputs ({}): {}\n\n", m.state_count(),
                   Join(m.states), m.input_count(), Join(m.inputs), m.output_count(), Join(m.outputs));
  s += "A =\n" + Matrix(m.A, m.states, m.states) + "\nB =\n" + Matrix(m.B, m.states, m.inputs) + "\n";
  s += "Eigenvalues (natural frequency [rad/s], damping ratio, time constant [s]):\n";
  for (const Mode& md : a.modes.modes) {
    s += fmt::format("  {:>26}   wn {:.4g}   zeta {:.4g}   tau {}\n", Complex(md.eigenvalue),
                     md.natural_frequency_rad_s, md.damping_ratio,
                     std::isfinite(md.time_constant_s) ? fmt::format("{:.4g}", md.time_constant_s) : "inf");
  }
  s += fmt::format("Stability: {}\n\n", a.modes.verdict);
  s += "Transmission zeros: ";
  if (a.transmission_zeros.empty()) s += "none";
  for (std::size_t i = 0; i < a.transmission_zeros.size(); ++i)
    s += (i ? ", " : "") + Complex(a.transmission_zeros[i]);
  s += "\n";
  s += fmt::format(
      "Controllability rank {} of {}, observability rank {} of {} (SVD, relative tolerance {:g})\n",
      a.controllability.rank, a.controllability.full, a.observability.rank, a.observability.full,
      a.controllability.tolerance);
  int bad = 0;
  for (const PbhResult& p : a.pbh) {
    if (!p.controllable || !p.observable) {
      s += fmt::format("  PBH: eigenvalue {} is {}{}\n", Complex(p.eigenvalue),
                       p.controllable ? "" : "uncontrollable ", p.observable ? "" : "unobservable");
      ++bad;
    }
  }
  if (bad == 0) s += "  PBH: every eigenvalue controllable and observable\n";
  s += fmt::format("Condition number of A (2-norm): {}\n",
                   std::isfinite(a.condition_number) ? fmt::format("{:.4g}", a.condition_number) : "inf");
  s += fmt::format("Minimal realisation: order {} of {}\n", a.minimal_order, m.state_count());
  if (a.square) {
    if (a.dominance_available) {
      s += fmt::format(
          "\nInteraction over {:.3g}-{:.3g} rad/s ({} points): row dominance 2-norm {:.4g}, column {:.4g}\n",
          a.dominance.w_rad_s(0), a.dominance.w_rad_s(a.dominance.w_rad_s.size() - 1),
          a.dominance.w_rad_s.size(), a.dominance.row_norm, a.dominance.col_norm);
    }
    s += fmt::format("Condition number of G(jw) peaks at {:.4g} rad/s: {:.4g}\n", a.sigma_peak_w_rad_s,
                     a.sigma_peak_condition);
    for (const Scaling& sc : a.scalings) {
      s += fmt::format(
          "Scaling {} at {:g} rad/s: measure {:.4g} -> {:.4g}; max row ratio {:.4g} -> {:.4g}; max column "
          "ratio {:.4g} -> {:.4g}\n",
          ScalingName(sc.method), sc.w_rad_s, sc.measure_before, sc.measure_after, sc.row_dominance_before,
          sc.row_dominance_after, sc.col_dominance_before, sc.col_dominance_after);
      s +=
          fmt::format("  pairing {}\n  pre  {}\n  post {}\n", Pairing(sc, a),
                      fmt::format("{:.4g}", fmt::join(sc.pre.data(), sc.pre.data() + sc.pre.size(), " ")),
                      fmt::format("{:.4g}", fmt::join(sc.post.data(), sc.post.data() + sc.post.size(), " ")));
    }
  }
  for (const auto& n : a.notes) s += "Note: " + n + "\n";
  return s;
}

std::string ReportMarkdown(const LinearAnalysis& a) {
  const StateSpace& m = a.model;
  std::string s = fmt::format("# Linear analysis\n\n{}\n\n", a.description);
  auto table = [](const MatX& x, const std::vector<std::string>& rows, const std::vector<std::string>& cols) {
    std::string t = "| |";
    for (const auto& c : cols) t += " " + c + " |";
    t += "\n|---|";
    for (std::size_t i = 0; i < cols.size(); ++i) t += "---|";
    t += "\n";
    for (Eigen::Index i = 0; i < x.rows(); ++i) {
      t += "| " + rows[static_cast<std::size_t>(i)] + " |";
      for (Eigen::Index j = 0; j < x.cols(); ++j) t += fmt::format(" {:.4g} |", x(i, j));
      t += "\n";
    }
    return t;
  };
  s += "## A\n\n" + table(m.A, m.states, m.states) + "\n## B\n\n" + table(m.B, m.states, m.inputs) + "\n";
  s += "## Modes\n\n| eigenvalue | natural frequency [rad/s] | damping ratio | time constant [s] "
       "|\n|---|---|---|---|\n";
  for (const Mode& md : a.modes.modes) {
    s += fmt::format("| {} | {:.4g} | {:.4g} | {} |\n", Complex(md.eigenvalue), md.natural_frequency_rad_s,
                     md.damping_ratio,
                     std::isfinite(md.time_constant_s) ? fmt::format("{:.4g}", md.time_constant_s) : "inf");
  }
  s += fmt::format("\n**Stability:** {}\n\n## Structure\n\n", a.modes.verdict);
  std::string zeros;
  for (const auto& z : a.transmission_zeros) zeros += (zeros.empty() ? "" : ", ") + Complex(z);
  s += fmt::format("- transmission zeros: {}\n", zeros.empty() ? "none" : zeros);
  s += fmt::format("- controllability rank {} of {}, observability rank {} of {} (relative tolerance {:g})\n",
                   a.controllability.rank, a.controllability.full, a.observability.rank, a.observability.full,
                   a.controllability.tolerance);
  s += fmt::format("- condition number of A: {}\n",
                   std::isfinite(a.condition_number) ? fmt::format("{:.4g}", a.condition_number) : "inf");
  s += fmt::format("- minimal realisation: order {} of {}\n", a.minimal_order, m.state_count());
  if (a.square) {
    s += "\n## Interaction\n\n";
    if (a.dominance_available) {
      s += fmt::format("- row dominance 2-norm {:.4g}, column dominance 2-norm {:.4g}\n",
                       a.dominance.row_norm, a.dominance.col_norm);
    }
    s += fmt::format("- condition number of G(jw) peaks at {:.4g} rad/s ({:.4g})\n\n", a.sigma_peak_w_rad_s,
                     a.sigma_peak_condition);
    s += "| scaling | measure before | after | max row ratio before | after | max column ratio before | "
         "after | pairing |\n";
    s += "|---|---|---|---|---|---|---|---|\n";
    for (const Scaling& sc : a.scalings) {
      s += fmt::format("| {} | {:.4g} | {:.4g} | {:.4g} | {:.4g} | {:.4g} | {:.4g} | {} |\n",
                       ScalingName(sc.method), sc.measure_before, sc.measure_after, sc.row_dominance_before,
                       sc.row_dominance_after, sc.col_dominance_before, sc.col_dominance_after,
                       Pairing(sc, a));
    }
  }
  if (!a.notes.empty()) {
    s += "\n## Notes\n\n";
    for (const auto& n : a.notes) s += "- " + n + "\n";
  }
  return s;
}

}  // namespace rovbench
