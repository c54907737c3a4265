// rovbench analyze, run as a user runs it.
#include <gtest/gtest.h>
#include <unistd.h>

#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "run_cli.h"

namespace fs = std::filesystem;

namespace rovbench {
namespace {

struct CmdResult {
  int status;
  std::string out;  // standard output only
  std::string all;  // standard output and error
};

CmdResult Analyze(const std::string& args) {
  const test::CmdResult out = test::RunCli("analyze " + args, "2>/dev/null");
  const test::CmdResult all = test::RunCli("analyze " + args, "2>&1");
  EXPECT_EQ(out.status, all.status);
  return {out.status, out.output, all.output};
}

TEST(AnalyzeCli, BookSection41FiguresInJson) {
  const CmdResult r = Analyze("--operating-point u=0.001,w=0.05,psi=1.57 --format json");
  ASSERT_EQ(r.status, 0) << r.all;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_NEAR(j["A"][3][1].get<double>(), -1.8933, 0.5e-4);  // Eq. 4.2
  EXPECT_NEAR(j["A"][0][4].get<double>(), -0.1054, 0.5e-4);
  EXPECT_NEAR(j["B"][2][2].get<double>(), 0.0050, 0.5e-4);
  EXPECT_EQ(j["states"].size(), 6u);
  EXPECT_EQ(j["eigenvalues"].size(), 6u);
  EXPECT_EQ(j["controllability_rank"].get<int>(), 6);
  EXPECT_EQ(j["observability_rank"].get<int>(), 6);
  EXPECT_TRUE(j["transmission_zeros"].empty());  // "no zeros were detected" (Sect. 4.1)
  EXPECT_TRUE(j["condition_number"].is_null() || j["condition_number"].get<double>() > 1e15);
  // Sect. 4.6.1 (docs/model.md): dominance 2-norms 3.21e3 and 7.6e5, within 1 %.
  EXPECT_NEAR(j["dominance"]["row_norm"].get<double>(), 3.21e3, 0.01 * 3.21e3);
  EXPECT_NEAR(j["dominance"]["col_norm"].get<double>(), 7.6e5, 0.01 * 7.6e5);
  // Fig. 4.18: the condition number of G(jw) peaks near 0.387 rad/s (grid spacing ~3.5 %).
  EXPECT_NEAR(j["condition_number_peak"]["w_rad_s"].get<double>(), 0.387, 0.02);
  EXPECT_EQ(j["scalings"].size(), 3u);
  for (const auto& s : j["scalings"]) {
    EXPECT_LE(s["measure_after"].get<double>(), s["measure_before"].get<double>() * (1 + 1e-12))
        << s["method"];
  }
}

TEST(AnalyzeCli, ExactReducedModelAndPlots) {
  const fs::path dir = fs::temp_directory_path() / ("rovbench_analyze_plots_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  const CmdResult r = Analyze(
      "--method exact --model vertical --operating-point u=0.3,w=0.1 --inputs 0,0,2,2,10,10 "
      "--format json --plots " +
      dir.string() + " --duration 60");
  ASSERT_EQ(r.status, 0) << r.all;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["states"], nlohmann::json({"x", "z", "theta", "u", "w", "q"}));
  EXPECT_EQ(j["inputs"].size(), 6u);
  EXPECT_TRUE(j.contains("dominance"));  // C = I: 6 outputs for 6 inputs, a square model
  EXPECT_EQ(j["observability_rank"].get<int>(), 6);
  // Three in-plane degrees of freedom driven by six thrusters through a 6-output C = I model: G has
  // rank 3, so there is no singular-value plot, and the report says why.
  for (const char* png : {"nyquist_array.png", "step_response.png"}) {
    EXPECT_GT(fs::file_size(dir / png), 10000u) << png;
  }
  EXPECT_FALSE(fs::exists(dir / "singular_values.png"));
  EXPECT_EQ(j["condition_number_peak"]["value"], nullptr);
  fs::remove_all(dir);
}

TEST(AnalyzeCli, BookPlotsAndMarkdown) {
  const fs::path dir =
      fs::temp_directory_path() / ("rovbench_analyze_book_plots_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  const CmdResult r = Analyze(
      "--operating-point u=0.001,w=0.05,psi=1.57 --format markdown --step-inputs 0,0,2,2,0,0 "
      "--plots " +
      dir.string());
  ASSERT_EQ(r.status, 0) << r.all;
  EXPECT_NE(r.out.find("| eigenvalue |"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("perron-frobenius"), std::string::npos) << r.out;
  for (const char* png : {"nyquist_array.png", "singular_values.png", "step_response.png"}) {
    EXPECT_GT(fs::file_size(dir / png), 10000u) << png;
  }
  fs::remove_all(dir);
}

TEST(AnalyzeCli, TextReportNamesTheFigures) {
  const CmdResult r = Analyze("--operating-point u=0.001,w=0.05,psi=1.57");
  ASSERT_EQ(r.status, 0) << r.all;
  EXPECT_NE(r.out.find("Controllability rank 6 of 6"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("marginally stable"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("Transmission zeros: none"), std::string::npos) << r.out;
}

TEST(AnalyzeCli, BadInputExitsWith2AndSaysWhat) {
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"--operating-point foo=1", "unknown state 'foo'"},
      {"--operating-point u=nan", "not a finite number"},
      {"--operating-point u", "not name=value"},
      {"--operating-point u=1,u=2", "given twice"},
      {"--frequency-grid 2,-5,100", "not increasing"},
      {"--frequency-grid -5,2,0", "empty"},
      {"--frequency-grid -5,2", "LO,HI,N"},
      {"--model vertical", "use --method exact"},
      {"--method exact --model vertical --operating-point v=0.1", "not a state of the vertical model"},
      {"--plane horizontal --operating-point w=0.1", "no w"},
      {"--method exact --plane vertical", "--plane"},
      {"--method exact --inputs 1,2", "--inputs"},
      {"--format yaml", "--format"},
      {"--scaling-frequency -1", "--scaling-frequency"},
      {"--plots /nonexistent/dir", "not a directory"},
  };
  for (const auto& [args, fragment] : cases) {
    const CmdResult r = Analyze(args);
    EXPECT_EQ(r.status, 2) << args << "\n" << r.all;
    EXPECT_NE(r.all.find(fragment), std::string::npos) << args << "\n" << r.all;
  }
}

}  // namespace
}  // namespace rovbench
