# Figures (PLplot PNGs) and reports (text, Markdown, CSV, JSON).
add_rovbench_layer(report
  SOURCES plot.cc analysis_plots.cc analysis_report.cc comparison_report.cc identification_plots.cc
          montecarlo_report.cc suite_report.cc
  PUBLIC rovbench::io
  PRIVATE fmt::fmt nlohmann_json::nlohmann_json PkgConfig::PLPLOT)
