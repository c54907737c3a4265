#include "rovbench/report/montecarlo_report.h"

#include <fmt/format.h>
#include <plplot/plstream.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <iterator>
#include <limits>
#include <stdexcept>
#include <vector>

#include "plot_util.h"
#include "rovbench/common/errors.h"
#include "rovbench/io/atomic_file.h"

namespace rovbench {

namespace {

namespace fs = std::filesystem;
using plotutil::AxisRange;
using plotutil::Escaped;

// Shortest round-trip text; "inf" for a settling time that never came; "" for missing.
std::string CsvNumber(double v) {
  if (std::isnan(v)) return "";
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  return fmt::format("{}", v);
}

std::string CsvField(const std::string& s) {
  if (s.find_first_of(",\"\r\n") == std::string::npos) return s;
  std::string out = "\"";
  for (const char ch : s) {
    if (ch == '"') out += '"';
    out += ch;
  }
  return out + "\"";
}

std::string Cell(double v) {
  if (std::isnan(v)) return "-";
  if (std::isinf(v)) return "never";
  return fmt::format("{:.4g}", v);
}

std::string QuantileCell(const MetricSummary& m) {
  if (m.count == 0) return "-";
  return fmt::format("{} [{}, {}]", Cell(m.median), Cell(m.q05), Cell(m.q95));
}

int MetricIndex(const std::string& name) {
  const auto& metrics = MonteCarloMetrics();
  for (int i = 0; i < kMonteCarloMetricCount; ++i) {
    if (name == metrics[static_cast<std::size_t>(i)].name) return i;
  }
  throw std::logic_error("unknown Monte Carlo metric " + name);
}

void WriteText(const std::string& tmp, const std::string& path, const std::string& text) {
  std::FILE* f = std::fopen(tmp.c_str(), "wb");
  if (f == nullptr) throw InputError(fmt::format("{}: cannot write: {}", path, std::strerror(errno)));
  int err = 0;
  if (std::fwrite(text.data(), 1, text.size(), f) != text.size()) err = errno;
  // fclose flushes, so it can be the first to report a full disk.
  if (std::fclose(f) != 0 && err == 0) err = errno;
  if (err != 0) throw InputError(fmt::format("{}: cannot write: {}", path, std::strerror(err)));
}

// --------------------------------------------------------------------------------------- box plots

constexpr int kPageWidthPx = 1500;
constexpr int kPageHeightPx = 1000;
constexpr PLINT kInk = 1;
constexpr PLINT kGrid = 2;
constexpr PLINT kFirstColour = 3;
// One colour per controller, as in the comparison plot (plot.cc).
constexpr int kColours[][3] = {{0, 90, 200},  {220, 60, 30}, {0, 150, 70},  {150, 60, 180},
                               {230, 150, 0}, {0, 170, 190}, {120, 80, 40}, {240, 90, 170}};
constexpr int kColourCount = static_cast<int>(std::size(kColours));

struct Box {
  std::vector<PLFLT> values;  // the ok samples' finite values
  MetricSummary stats;
};

void DrawPanel(plstream& pls, const std::string& metric, const std::string& unit,
               const std::vector<Box>& boxes, const std::vector<std::string>& labels,
               const std::vector<long>& failed, double vx0, double vx1, double vy0, double vy1) {
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (const Box& b : boxes) {
    for (const PLFLT v : b.values) {
      lo = std::min(lo, v);
      hi = std::max(hi, v);
    }
  }
  if (!std::isfinite(lo)) lo = hi = 0.0;
  double y_lo = 0.0, y_hi = 0.0;
  AxisRange(lo, hi, 0.08, &y_lo, &y_hi);
  const double n = static_cast<double>(boxes.size());
  pls.vpor(vx0, vx1, vy0, vy1);
  pls.wind(0.5, n + 0.5, y_lo, y_hi);
  pls.col0(kGrid);
  pls.width(1.0);
  pls.box("", 0.0, 0, "g", 0.0, 0);
  pls.col0(kInk);
  pls.box("bc", 0.0, 0, "bcnstv", 0.0, 0);
  pls.mtex("t", 1.2, 0.5, 0.5, Escaped(metric).c_str());
  pls.mtex("l", 5.5, 0.5, 0.5, Escaped("[" + unit + "]").c_str());

  constexpr double kHalf = 0.25;  // half the box width, in controller slots
  for (std::size_t i = 0; i < boxes.size(); ++i) {
    const Box& b = boxes[i];
    const double x = static_cast<double>(i) + 1.0;
    const double at = (static_cast<double>(i) + 0.5) / n;  // the slot's centre along the axis
    pls.col0(kInk);
    pls.schr(0.0, 0.45);
    pls.mtex("b", 1.5, at, 0.5, Escaped(labels[i]).c_str());
    const std::string n_text = failed[i] > 0 ? fmt::format("n = {} ({} failed)", b.values.size(), failed[i])
                                             : fmt::format("n = {}", b.values.size());
    pls.mtex("b", 2.8, at, 0.5, n_text.c_str());
    pls.schr(0.0, 0.5);
    const MetricSummary& s = b.stats;
    if (b.values.empty() || !std::isfinite(s.q05) || !std::isfinite(s.q95)) {
      pls.mtex("t", -2.0, at, 0.5, "no ok samples");
      continue;
    }
    pls.col0(kFirstColour + static_cast<PLINT>(i % kColourCount));
    pls.width(1.5);
    // Whiskers with caps.
    const PLFLT wx[2] = {x, x};
    const PLFLT upper[2] = {s.q75, s.q95}, lower[2] = {s.q25, s.q05};
    pls.line(2, wx, upper);
    pls.line(2, wx, lower);
    const PLFLT cx[2] = {x - 0.5 * kHalf, x + 0.5 * kHalf};
    const PLFLT cap_hi[2] = {s.q95, s.q95}, cap_lo[2] = {s.q05, s.q05};
    pls.line(2, cx, cap_hi);
    pls.line(2, cx, cap_lo);
    // The box, then the median across it.
    const PLFLT bx[5] = {x - kHalf, x + kHalf, x + kHalf, x - kHalf, x - kHalf};
    const PLFLT by[5] = {s.q25, s.q25, s.q75, s.q75, s.q25};
    pls.line(5, bx, by);
    pls.width(3.0);
    const PLFLT mx[2] = {x - kHalf, x + kHalf}, my[2] = {s.median, s.median};
    pls.line(2, mx, my);
    pls.width(1.0);
    // The samples beyond the whiskers.
    std::vector<PLFLT> ox, oy;
    for (const PLFLT v : b.values) {
      if (v < s.q05 || v > s.q95) {
        ox.push_back(x);
        oy.push_back(v);
      }
    }
    if (!ox.empty()) pls.poin(static_cast<PLINT>(ox.size()), ox.data(), oy.data(), 1);
  }
  pls.width(1.0);
}

void RenderBoxes(const MonteCarloResult& r, const MonteCarloSummary& s, const std::string& file,
                 const std::string& title) {
  plstream pls;
  pls.sdev("pngcairo");
  pls.sfnam(file.c_str());
  pls.spage(0.0, 0.0, kPageWidthPx, kPageHeightPx, 0, 0);
  pls.scolbg(255, 255, 255);
  pls.scol0(kInk, 0, 0, 0);
  pls.scol0(kGrid, 210, 210, 210);
  for (int i = 0; i < kColourCount; ++i)
    pls.scol0(kFirstColour + i, kColours[i][0], kColours[i][1], kColours[i][2]);
  pls.init();
  pls.adv(0);
  pls.schr(0.0, 0.5);

  const auto& metrics = MonteCarloMetrics();
  constexpr double kLeft = 0.075, kRight = 0.985, kColGap = 0.075;
  constexpr double kTop = 0.87, kRowHeight = 0.30, kRowGap = 0.14;
  const double col_width = (kRight - kLeft - 2 * kColGap) / 3.0;
  const std::vector<std::string>& panel_metrics = BoxPlotMetrics();
  std::vector<long> failed;
  for (const ControllerSummary& c : s.controllers) failed.push_back(c.failed);
  for (std::size_t p = 0; p < panel_metrics.size(); ++p) {
    const int m = MetricIndex(panel_metrics[p]);
    std::vector<Box> boxes(r.controllers.size());
    for (std::size_t c = 0; c < r.controllers.size(); ++c) {
      for (const SampleResult& sample : r.samples) {
        const ControllerOutcome& o = sample.outcomes[c];
        const double v = o.metrics[static_cast<std::size_t>(m)];
        if (o.ok && std::isfinite(v)) boxes[c].values.push_back(v);
      }
      boxes[c].stats = s.controllers[c].metrics[static_cast<std::size_t>(m)];
    }
    const int row = static_cast<int>(p) / 3, col = static_cast<int>(p) % 3;
    const double top = kTop - row * (kRowHeight + kRowGap);
    const double x0 = kLeft + col * (col_width + kColGap);
    DrawPanel(pls, metrics[static_cast<std::size_t>(m)].name, metrics[static_cast<std::size_t>(m)].unit,
              boxes, r.controllers, failed, x0, x0 + col_width, top - kRowHeight, top);
  }

  pls.vpor(0.0, 1.0, 0.0, 1.0);
  pls.wind(0.0, 1.0, 0.0, 1.0);
  pls.col0(kInk);
  pls.schr(0.0, 0.85);
  pls.ptex(0.5, 0.955, 1.0, 0.0, 0.5, Escaped(title).c_str());
  pls.schr(0.0, 0.6);
  pls.ptex(
      0.5, 0.02, 1.0, 0.0, 0.5,
      "Ok samples only. Box: 25 % to 75 % quantile; thick line: median; whiskers: 5 % and 95 % quantiles "
      "(type 7); dots: samples beyond the whiskers.");
}

}  // namespace

std::string FormatSummary(const MonteCarloSummary& s, SummaryFormat format) {
  const bool md = format == SummaryFormat::Markdown;
  const auto& metrics = MonteCarloMetrics();
  std::vector<std::vector<std::string>> rows;
  std::vector<std::string> header{"metric"};
  std::vector<std::string> counts{"ok / failed samples"};
  for (const ControllerSummary& c : s.controllers) {
    header.push_back(md ? fmt::format("{}: median [5 %, 95 %]", c.label) : c.label);
    counts.push_back(fmt::format("{} / {}", c.ok, c.failed));
  }
  rows.push_back(counts);
  for (int m = 0; m < kMonteCarloMetricCount; ++m) {
    const MetricInfo& info = metrics[static_cast<std::size_t>(m)];
    std::vector<std::string> row{fmt::format("{} [{}]", info.name, info.unit)};
    for (const ControllerSummary& c : s.controllers)
      row.push_back(QuantileCell(c.metrics[static_cast<std::size_t>(m)]));
    rows.push_back(row);
  }
  std::string out;
  if (md) {
    out += fmt::format("| {} |\n|", fmt::join(header, " | "));
    for (std::size_t i = 0; i < header.size(); ++i) out += i == 0 ? "---|" : "---:|";
    out += "\n";
    for (const auto& row : rows) out += fmt::format("| {} |\n", fmt::join(row, " | "));
    out += fmt::format(
        "\n{} samples. Cells: median [5 %, 95 %] over the ok samples (quantiles by linear interpolation, "
        "Hyndman-Fan type 7); \"never\": did not settle; \"-\": no values (no step in that degree of "
        "freedom, or no ok sample).\n",
        s.samples);
    return out;
  }
  std::vector<std::size_t> width(header.size(), 0);
  auto measure = [&](const std::vector<std::string>& row) {
    for (std::size_t i = 0; i < row.size(); ++i) width[i] = std::max(width[i], row[i].size());
  };
  measure(header);
  for (const auto& row : rows) measure(row);
  auto line = [&](const std::vector<std::string>& row) {
    std::string l;
    for (std::size_t i = 0; i < row.size(); ++i) {
      l += i == 0 ? fmt::format("{:<{}}", row[i], width[i]) : fmt::format("  {:>{}}", row[i], width[i]);
    }
    return l + "\n";
  };
  out += line(header);
  for (const auto& row : rows) out += line(row);
  out += fmt::format(
      "{} samples; median [5 %, 95 %] of the ok samples (type 7 quantiles); never: did not "
      "settle; -: no values\n",
      s.samples);
  return out;
}

std::string SamplesCsv(const MonteCarloResult& r) {
  fmt::memory_buffer b;
  auto out = std::back_inserter(b);
  fmt::format_to(out, "sample,seed,controller,status,reason");
  for (const ResolvedParameter& p : r.parameters) fmt::format_to(out, ",{}", CsvField(p.name));
  for (const MetricInfo& m : MonteCarloMetrics()) fmt::format_to(out, ",{}", m.name);
  fmt::format_to(out, "\n");
  for (const SampleResult& s : r.samples) {
    for (std::size_t c = 0; c < r.controllers.size(); ++c) {
      const ControllerOutcome& o = s.outcomes[c];
      fmt::format_to(out, "{},{},{},{},{}", s.index, s.seed, CsvField(r.controllers[c]),
                     o.ok ? "ok" : "failed", CsvField(o.reason));
      for (const double v : s.parameters) fmt::format_to(out, ",{}", CsvNumber(v));
      for (const double v : o.metrics) fmt::format_to(out, ",{}", CsvNumber(v));
      fmt::format_to(out, "\n");
    }
  }
  return fmt::to_string(b);
}

std::string SummaryCsv(const MonteCarloSummary& s) {
  std::string out = "controller,metric,unit,ok,failed,count,q05,q25,median,q75,q95\n";
  const auto& metrics = MonteCarloMetrics();
  for (const ControllerSummary& c : s.controllers) {
    for (int m = 0; m < kMonteCarloMetricCount; ++m) {
      const MetricSummary& ms = c.metrics[static_cast<std::size_t>(m)];
      const MetricInfo& info = metrics[static_cast<std::size_t>(m)];
      out += fmt::format("{},{},{},{},{},{},{},{},{},{},{}\n", CsvField(c.label), info.name,
                         CsvField(info.unit), c.ok, c.failed, ms.count, CsvNumber(ms.q05), CsvNumber(ms.q25),
                         CsvNumber(ms.median), CsvNumber(ms.q75), CsvNumber(ms.q95));
    }
  }
  return out;
}

const std::vector<std::string>& BoxPlotMetrics() {
  static const std::vector<std::string> m{"position_error_2norm", "position_iae",     "position_error_final",
                                          "effort_abs",           "time_saturated_s", "max_abs_pitch"};
  return m;
}

void PlotMonteCarloBoxes(const MonteCarloResult& r, const MonteCarloSummary& s, const std::string& png_path,
                         const std::string& title) {
  if (r.controllers.empty() || s.controllers.size() != r.controllers.size()) {
    throw RunError(fmt::format("{}: the summary does not match the result", png_path));
  }
  // Render returns only after its plstream is destroyed, i.e. the PNG is complete and closed.
  WriteFileAtomically(png_path, [&](const std::string& tmp) { RenderBoxes(r, s, tmp, title); });
}

void WriteMonteCarloReport(const MonteCarloResult& r, const std::string& dir, const std::string& title,
                           const std::string& description) {
  std::error_code ec;
  if (fs::exists(dir, ec) && !fs::is_directory(dir, ec)) {
    throw InputError(fmt::format("{}: cannot write: exists and is not a directory", dir));
  }
  fs::create_directories(dir, ec);
  if (ec) throw InputError(fmt::format("{}: cannot create the directory: {}", dir, ec.message()));
  const MonteCarloSummary s = Summarize(r);
  const std::string samples = SamplesCsv(r);
  const std::string summary_csv = SummaryCsv(s);
  const std::string summary_md =
      fmt::format("# {}\n\n{}{}", title, description.empty() ? "" : description + "\n\n",
                  FormatSummary(s, SummaryFormat::Markdown));
  const fs::path d(dir);
  const std::string p_samples = (d / "samples.csv").string(), p_csv = (d / "summary.csv").string(),
                    p_md = (d / "summary.md").string(), p_png = (d / "boxplots.png").string();
  // Nested: each file is complete in its temporary before the innermost (the plot) is rendered, and
  // the renames happen only once everything was written, innermost first. A failure anywhere before
  // the renames removes every temporary and leaves no file of this run.
  WriteFileAtomically(p_samples, [&](const std::string& t1) {
    WriteText(t1, p_samples, samples);
    WriteFileAtomically(p_csv, [&](const std::string& t2) {
      WriteText(t2, p_csv, summary_csv);
      WriteFileAtomically(p_md, [&](const std::string& t3) {
        WriteText(t3, p_md, summary_md);
        PlotMonteCarloBoxes(r, s, p_png, title);
      });
    });
  });
}

}  // namespace rovbench
