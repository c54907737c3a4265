#include "rovbench/report/comparison_report.h"

#include <fmt/format.h>
#include <cmath>
#include <nlohmann/json.hpp>

#include "rovbench/common/errors.h"
#include "rovbench/model/types.h"

namespace rovbench {

namespace {

using json = nlohmann::ordered_json;  // keys in the order written, for readers

// A figure for a table cell: "never" for a settling time that never came.
std::string Cell(double v, const char* fmt_spec = "{:.4g}") {
  if (std::isinf(v)) return "never";
  if (!std::isfinite(v)) return "-";
  return fmt::format(fmt::runtime(fmt_spec), v);
}

// Settling time or overshoot; "-" where the degree of freedom ends where it started (no step).
std::string StepCell(const DofMetrics& d, bool settling) {
  if (!d.has_step) return "-";
  return settling ? Cell(d.settling_time_s, "{:.1f}") : Cell(d.overshoot_pct, "{:.2f}");
}

struct Column {
  const char* header;
  std::string (*value)(const ComparisonRun&);
};

// The headline columns of the text and Markdown tables.
const std::vector<Column>& HeadlineColumns() {
  static const std::vector<Column> cols{
      {"||e_xyz||_2 [m s^.5]", [](const ComparisonRun& r) { return Cell(r.metrics.position_error_2norm); }},
      {"IAE_xyz [m s]", [](const ComparisonRun& r) { return Cell(r.metrics.position_iae); }},
      {"settle x [s]", [](const ComparisonRun& r) { return StepCell(r.metrics.dof[0], true); }},
      {"settle y [s]", [](const ComparisonRun& r) { return StepCell(r.metrics.dof[1], true); }},
      {"overshoot x [%]", [](const ComparisonRun& r) { return StepCell(r.metrics.dof[0], false); }},
      {"overshoot y [%]", [](const ComparisonRun& r) { return StepCell(r.metrics.dof[1], false); }},
      {"final ||e_xyz|| [m]",
       [](const ComparisonRun& r) { return Cell(r.metrics.position_error_final, "{:.3g}"); }},
      {"ss error z [m]",
       [](const ComparisonRun& r) { return Cell(r.metrics.dof[2].steady_state_error, "{:.3g}"); }},
      {"int|u| [V s]", [](const ComparisonRun& r) { return Cell(r.metrics.effort_abs); }},
      {"int u^2 [V^2 s]", [](const ComparisonRun& r) { return Cell(r.metrics.effort_sq); }},
      {"saturated [s]", [](const ComparisonRun& r) { return Cell(r.metrics.time_saturated_s, "{:.3g}"); }},
      {"max |roll| [rad]", [](const ComparisonRun& r) { return Cell(r.metrics.max_abs_roll, "{:.3g}"); }},
      {"max |pitch| [rad]", [](const ComparisonRun& r) { return Cell(r.metrics.max_abs_pitch, "{:.3g}"); }},
  };
  return cols;
}

std::string Text(const Comparison& c, bool markdown) {
  const auto& cols = HeadlineColumns();
  std::vector<std::vector<std::string>> rows;
  std::vector<std::string> header{"controller"};
  for (const Column& col : cols) header.emplace_back(col.header);
  for (const ComparisonRun& r : c.runs) {
    std::vector<std::string> row{r.label};
    for (const Column& col : cols) row.push_back(r.ok ? col.value(r) : "-");
    rows.push_back(row);
  }
  std::string out;
  if (markdown) {
    out += fmt::format("**{}**: {}\n\n", c.vehicle, c.task);
    auto line = [](const std::vector<std::string>& cells) {
      std::string s = "|";
      for (const std::string& x : cells) {
        std::string cell;
        for (const char ch : x) cell += ch == '|' ? std::string("\\|") : std::string(1, ch);
        s += " " + cell + " |";
      }
      return s + "\n";
    };
    out += line(header);
    std::string sep = "|---|";
    for (std::size_t i = 0; i < cols.size(); ++i) sep += "---:|";
    out += sep + "\n";
    for (const auto& row : rows) out += line(row);
  } else {
    out += fmt::format("vehicle  {}\ntask     {}\n\n", c.vehicle, c.task);
    std::vector<std::size_t> width(header.size());
    for (std::size_t i = 0; i < header.size(); ++i) {
      width[i] = header[i].size();
      for (const auto& row : rows) width[i] = std::max(width[i], row[i].size());
    }
    auto line = [&](const std::vector<std::string>& cells) {
      std::string s;
      for (std::size_t i = 0; i < cells.size(); ++i) {
        s += i == 0 ? fmt::format("{:<{}}", cells[i], width[i]) : fmt::format("  {:>{}}", cells[i], width[i]);
      }
      return s + "\n";
    };
    out += line(header);
    for (const auto& row : rows) out += line(row);
  }
  bool first_note = true;
  for (const ComparisonRun& r : c.runs) {
    if (!r.ok) out += fmt::format("\n{}{} failed: {}\n", markdown ? "- " : "", r.label, r.failure);
    if (r.ok && !r.diagnostics.empty()) {
      out +=
          fmt::format("{}{}{}: {}\n", first_note ? "\n" : "", markdown ? "- " : "", r.label, r.diagnostics);
      first_note = false;
    }
  }
  return out;
}

std::string CsvNumber(double v) {
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  if (std::isnan(v)) return "nan";
  return fmt::format("{:.10g}", v);
}

// RFC 4180 quoting for a label with a comma, quote or line break.
std::string CsvField(const std::string& s) {
  if (s.find_first_of(",\"\r\n") == std::string::npos) return s;
  std::string out = "\"";
  for (const char ch : s) out += ch == '"' ? std::string("\"\"") : std::string(1, ch);
  return out + "\"";
}

std::string Csv(const Comparison& c) {
  std::vector<std::string> head{"controller", "status"};
  for (const char* k : {"position_error_2norm", "position_iae", "position_error_final", "effort_abs",
                        "effort_sq", "time_saturated_s", "max_abs_roll", "max_abs_pitch", "wall_time_s"}) {
    head.emplace_back(k);
  }
  for (int i = 0; i < 6; ++i) {
    for (const char* k :
         {"iae", "ise", "itae", "error_2norm", "overshoot_pct", "settling_time_s", "steady_state_error"}) {
      head.push_back(fmt::format("{}_{}", kStateNames[i], k));
    }
  }
  std::string out = fmt::format("{}\n", fmt::join(head, ","));
  for (const ComparisonRun& r : c.runs) {
    const ClosedLoopMetrics& m = r.metrics;
    std::vector<std::string> row{CsvField(r.label), r.ok ? "ok" : "failed"};
    for (double v : {m.position_error_2norm, m.position_iae, m.position_error_final, m.effort_abs,
                     m.effort_sq, m.time_saturated_s, m.max_abs_roll, m.max_abs_pitch, r.wall_time_s}) {
      row.push_back(r.ok ? CsvNumber(v) : "nan");
    }
    for (const DofMetrics& d : m.dof) {
      const double no = std::nan("");
      for (double v : {d.iae, d.ise, d.itae, d.error_2norm, d.has_step ? d.overshoot_pct : no,
                       d.has_step ? d.settling_time_s : no, d.steady_state_error}) {
        row.push_back(r.ok ? CsvNumber(v) : "nan");
      }
    }
    out += fmt::format("{}\n", fmt::join(row, ","));
  }
  return out;
}

json Num(double v) { return std::isfinite(v) ? json(v) : json(nullptr); }

std::string Json(const Comparison& c) {
  json runs = json::array();
  for (const ComparisonRun& r : c.runs) {
    json j{{"controller", r.label}, {"ok", r.ok}};
    if (!r.ok) {
      j["failure"] = r.failure;
      runs.push_back(j);
      continue;
    }
    const ClosedLoopMetrics& m = r.metrics;
    j["position_error_2norm"] = Num(m.position_error_2norm);
    j["position_iae"] = Num(m.position_iae);
    j["position_error_final"] = Num(m.position_error_final);
    j["effort_abs"] = Num(m.effort_abs);
    j["effort_sq"] = Num(m.effort_sq);
    j["time_saturated_s"] = Num(m.time_saturated_s);
    j["max_abs_roll"] = Num(m.max_abs_roll);
    j["max_abs_pitch"] = Num(m.max_abs_pitch);
    j["wall_time_s"] = Num(r.wall_time_s);
    if (!r.diagnostics.empty()) j["diagnostics"] = r.diagnostics;
    json dofs = json::object();
    for (int i = 0; i < 6; ++i) {
      const DofMetrics& d = m.dof[static_cast<std::size_t>(i)];
      json dj{{"iae", Num(d.iae)},
              {"ise", Num(d.ise)},
              {"itae", Num(d.itae)},
              {"error_2norm", Num(d.error_2norm)},
              {"steady_state_error", Num(d.steady_state_error)},
              {"has_step", d.has_step}};
      if (d.has_step) {
        dj["overshoot_pct"] = Num(d.overshoot_pct);
        dj["settling_time_s"] = Num(d.settling_time_s);  // null: never settled
      }
      dofs[kStateNames[i]] = dj;
    }
    j["dof"] = dofs;
    runs.push_back(j);
  }
  const json doc{{"vehicle", c.vehicle}, {"task", c.task}, {"runs", runs}};
  return doc.dump(2) + "\n";
}

}  // namespace

ComparisonFormat ParseComparisonFormat(const std::string& name) {
  if (name == "text") return ComparisonFormat::Text;
  if (name == "markdown") return ComparisonFormat::Markdown;
  if (name == "csv") return ComparisonFormat::Csv;
  if (name == "json") return ComparisonFormat::Json;
  throw InputError(fmt::format("--format: unknown format '{}' (expected text, markdown, csv or json)", name));
}

std::string FormatComparison(const Comparison& c, ComparisonFormat format) {
  switch (format) {
    case ComparisonFormat::Text:
      return Text(c, false);
    case ComparisonFormat::Markdown:
      return Text(c, true);
    case ComparisonFormat::Csv:
      return Csv(c);
    case ComparisonFormat::Json:
      return Json(c);
  }
  return {};
}

}  // namespace rovbench
