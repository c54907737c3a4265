#include "rovbench/io/identification_data.h"

#include <atomic>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iterator>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <unistd.h>

#include "rovbench/common/errors.h"
#include "rovbench/model/vehicle.h"
#include "test_util.h"

namespace rovbench {
namespace {

namespace fs = std::filesystem;

bool SameBits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

// Values with long binary expansions, signs, a negative zero and the extremes of the doubles,
// so that a lossy format shows.
IdentificationData MakeData() {
  IdentificationData d;
  d.source = "made";
  constexpr int kN = 6;
  d.t.resize(kN);
  d.commands.resize(3, kN);
  d.channels = {"w", "r", "z", "ax"};
  d.units = {"m_s", "rad_s", "m", "m_s2"};
  d.values.resize(4, kN);
  for (int k = 0; k < kN; ++k) {
    d.t(k) = 0.01 * k;
    for (int j = 0; j < 3; ++j) d.commands(j, k) = (j - 1.5) * (k + 1) / 7.0;
    for (int i = 0; i < 4; ++i) d.values(i, k) = (i + 1) / 3.0 - k / 11.0 + 1e-13 * k;
  }
  d.values(0, 1) = -0.0;
  d.values(1, 2) = std::numeric_limits<double>::denorm_min();
  d.values(2, 3) = std::numeric_limits<double>::max();
  d.values(3, 4) = -std::numeric_limits<double>::min();
  d.commands(2, 5) = 1e-300;
  return d;
}

using test::ErrorOf;

class IdentificationDataTest : public ::testing::Test {
 protected:
  void SetUp() override {
    static std::atomic<int> counter{0};
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = fs::temp_directory_path() / ("rovbench_iddata_test_" + std::string(info->name()) + "_" +
                                        std::to_string(::getpid()) + "_" + std::to_string(counter++));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override {
    std::error_code ec;
    fs::remove_all(dir_, ec);
  }
  std::string Path(const std::string& name) const { return (dir_ / name).string(); }
  void WriteText(const std::string& name, const std::string& text) const {
    std::ofstream(dir_ / name, std::ios::binary) << text;
  }
  std::string ReadText(const std::string& name) const {
    std::ifstream in(dir_ / name, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  }
  std::vector<std::string> Listing() const {
    std::vector<std::string> names;
    for (const auto& e : fs::directory_iterator(dir_)) names.push_back(e.path().filename().string());
    return names;
  }
  // The message of the InputError that reading `text` gives.
  std::string ReadError(const std::string& text, const IdentificationReadOptions& o = {}) const {
    WriteText("bad.csv", text);
    return ErrorOf([&] { ReadIdentificationCsv(Path("bad.csv"), o); });
  }

  fs::path dir_;
};

void ExpectSameBits(const IdentificationData& a, const IdentificationData& b) {
  ASSERT_EQ(a.t.size(), b.t.size());
  ASSERT_EQ(a.commands.rows(), b.commands.rows());
  ASSERT_EQ(a.commands.cols(), b.commands.cols());
  ASSERT_EQ(a.values.rows(), b.values.rows());
  ASSERT_EQ(a.values.cols(), b.values.cols());
  EXPECT_EQ(a.channels, b.channels);
  EXPECT_EQ(a.units, b.units);
  for (Eigen::Index k = 0; k < a.t.size(); ++k) {
    EXPECT_TRUE(SameBits(a.t(k), b.t(k))) << k;
    for (Eigen::Index j = 0; j < a.commands.rows(); ++j)
      EXPECT_TRUE(SameBits(a.commands(j, k), b.commands(j, k)));
    for (Eigen::Index i = 0; i < a.values.rows(); ++i) {
      EXPECT_TRUE(SameBits(a.values(i, k), b.values(i, k))) << a.channels[i] << " " << k;
    }
  }
}

TEST_F(IdentificationDataTest, RoundTripIsBitExact) {
  const IdentificationData d = MakeData();
  WriteIdentificationCsv(d, Path("run.csv"));
  const IdentificationData back = ReadIdentificationCsv(Path("run.csv"));
  EXPECT_EQ(back.source, Path("run.csv"));
  ExpectSameBits(back, d);
  EXPECT_TRUE(std::signbit(back.values(0, 1)));
  EXPECT_EQ(Listing(), std::vector<std::string>{"run.csv"});  // no temporary left behind
}

TEST_F(IdentificationDataTest, HeaderCarriesTheUnits) {
  WriteIdentificationCsv(MakeData(), Path("run.csv"));
  std::istringstream in(ReadText("run.csv"));
  std::string line;
  ASSERT_TRUE(std::getline(in, line));
  EXPECT_EQ(line, "t_s,u1_V,u2_V,u3_V,w_m_s,r_rad_s,z_m,ax_m_s2");
  ASSERT_TRUE(std::getline(in, line));
  EXPECT_EQ(line.substr(0, 2), "0,");
  int rows = 1;
  while (std::getline(in, line)) ++rows;
  EXPECT_EQ(rows, 6);
}

TEST_F(IdentificationDataTest, ExperimentRecordRoundTrips) {
  const Model m = MakeModel(BenchmarkVehicle());
  std::mt19937_64 rng(5);
  ExperimentSetup setup;
  setup.sensors = NoisyBookSensors();
  HeaveStepOptions o;
  o.duration_s = 2.0;
  const Experiment e = HeaveStep(m, o, setup, rng);
  WriteIdentificationCsv(e.data, Path("heave.csv"));
  IdentificationReadOptions ro;
  ro.thruster_count = 6;
  ro.required_columns = {"w_m_s", "az_m_s2", "z_m"};
  const IdentificationData back = ReadIdentificationCsv(Path("heave.csv"), ro);
  ExpectSameBits(back, e.data);
  EXPECT_EQ(back.Unit("rdot"), "rad_s2");
  const std::string header = ReadText("heave.csv").substr(0, ReadText("heave.csv").find('\n'));
  EXPECT_EQ(header,
            "t_s,u1_V,u2_V,u3_V,u4_V,u5_V,u6_V,u_m_s,v_m_s,w_m_s,p_rad_s,q_rad_s,r_rad_s,phi_rad,theta_rad,"
            "psi_rad,ax_m_s2,ay_m_s2,az_m_s2,pdot_rad_s2,qdot_rad_s2,rdot_rad_s2,z_m");
}

TEST_F(IdentificationDataTest, NoCommandsCrLfAndBlankLines) {
  const IdentificationData d = [&] {
    WriteText("ok.csv", "t_s,w_m_s\r\n0,0.5\r\n\r\n0.01, -1e-3 \r\n\n");
    return ReadIdentificationCsv(Path("ok.csv"));
  }();
  ASSERT_EQ(d.samples(), 2);
  EXPECT_EQ(d.thruster_count(), 0);
  EXPECT_EQ(d.commands.cols(), 2);
  EXPECT_EQ(d.Channel("w")(1), -1e-3);
  EXPECT_EQ(d.t(1), 0.01);
}

TEST_F(IdentificationDataTest, InvalidRecordIsNotWritten) {
  WriteText("keep.csv", "old");
  IdentificationData d = MakeData();
  d.values(2, 4) = std::numeric_limits<double>::quiet_NaN();
  std::string msg = ErrorOf([&] { WriteIdentificationCsv(d, Path("keep.csv")); });
  EXPECT_NE(msg.find(Path("keep.csv")), std::string::npos) << msg;
  EXPECT_NE(msg.find("channel 'z'"), std::string::npos) << msg;
  EXPECT_EQ(ReadText("keep.csv"), "old");
  d = MakeData();
  d.units[1] = "deg_s";
  msg = ErrorOf([&] { WriteIdentificationCsv(d, Path("new.csv")); });
  EXPECT_NE(msg.find("unknown unit 'deg_s'"), std::string::npos) << msg;
  d = MakeData();
  d.channels[0] = "w_dvl";
  msg = ErrorOf([&] { WriteIdentificationCsv(d, Path("new.csv")); });
  EXPECT_NE(msg.find("'w_dvl'"), std::string::npos) << msg;
  d = MakeData();
  d.t(3) = d.t(2);
  msg = ErrorOf([&] { WriteIdentificationCsv(d, Path("new.csv")); });
  EXPECT_NE(msg.find("sample 3"), std::string::npos) << msg;
  EXPECT_EQ(Listing(), std::vector<std::string>{"keep.csv"});
  EXPECT_NE(ErrorOf([&] { WriteIdentificationCsv(MakeData(), Path("no_dir/x.csv")); }).find("no_dir"),
            std::string::npos);
}

struct ErrorCase {
  const char* what;
  std::string text;
  std::vector<std::string> expected;  // substrings of the message, after "<path>:"
  IdentificationReadOptions options = {};
};

TEST_F(IdentificationDataTest, ReaderErrorsNameTheLineAndColumn) {
  const std::string h = "t_s,u1_V,w_m_s,z_m\n";
  const std::vector<ErrorCase> cases = {
      {"empty", "", {"bad.csv:1:", "empty file"}},
      {"no time", "time,u1_V\n0,1\n", {"bad.csv:1:", "missing column t_s", "'time'"}},
      {"missing columns",
       h + "0,1,2,3\n",
       {"bad.csv:1:", "missing columns r_rad_s, rdot_rad_s2"},
       {-1, {"z_m", "r_rad_s", "rdot_rad_s2"}}},
      {"thruster count", h + "0,1,2,3\n", {"bad.csv:1:", "1 command column, expected 6"}, {6, {}}},
      {"command order", "t_s,u2_V,w_m_s\n0,1,2\n", {"bad.csv:1:", "column 2 'u2_V'", "u1_V"}},
      {"command after channel", "t_s,u1_V,w_m_s,u2_V\n0,1,2,3\n", {"bad.csv:1:", "column 4 'u2_V'"}},
      {"unknown unit",
       "t_s,w_ft_s\n0,1\n",
       {"bad.csv:1:", "column 2 'w_ft_s'", "unknown unit 'ft_s'", "m_s2"}},
      {"no unit", "t_s,w\n0,1\n", {"bad.csv:1:", "column 2 'w' has no unit"}},
      {"bad channel", "t_s,u3_m_s\n0,1\n", {"bad.csv:1:", "channel name 'u3'"}},
      {"duplicate", "t_s,w_m_s,w_m_s\n0,1,2\n", {"bad.csv:1:", "column 3 'w_m_s' repeats column 2"}},
      {"ragged short", h + "0,1,2,3\n0.01,1,2\n", {"bad.csv:3:", "3 cells, the header has 4 columns"}},
      {"ragged long", h + "0,1,2,3,4\n", {"bad.csv:2:", "5 cells, the header has 4 columns"}},
      {"not a number",
       h + "0,1,2,3\n0.01,1,abc,3\n",
       {"bad.csv:3:", "column 3 (w_m_s): 'abc' is not a number"}},
      {"empty cell", h + "0,1,,3\n", {"bad.csv:2:", "column 3 (w_m_s): '' is not a number"}},
      {"nan",
       h + "0,1,2,3\n0.01,1,2,3\n0.02,1,2,nan\n",
       {"bad.csv:4:", "column 4 (z_m): non-finite value 'nan'"}},
      {"inf", h + "0,-inf,2,3\n", {"bad.csv:2:", "column 2 (u1_V): non-finite value '-inf'"}},
      {"overflow", h + "0,1,1e999,3\n", {"bad.csv:2:", "column 3 (w_m_s): non-finite value '1e999'"}},
      {"time back",
       h + "0,1,2,3\n0.02,1,2,3\n0.01,1,2,3\n",
       {"bad.csv:4:", "time 0.01 s does not increase (line 3 has 0.02 s)"}},
      {"time repeated",
       h + "0,1,2,3\n\n0,1,2,3\n",
       {"bad.csv:4:", "time 0 s does not increase (line 2 has 0 s)"}},
      {"no rows", h, {"bad.csv:1:", "no data rows"}},
  };
  for (const ErrorCase& c : cases) {
    SCOPED_TRACE(c.what);
    const std::string msg = ReadError(c.text, c.options);
    for (const std::string& s : c.expected) EXPECT_NE(msg.find(s), std::string::npos) << msg;
  }
  const std::string missing = ErrorOf([&] { ReadIdentificationCsv(Path("none.csv")); });
  EXPECT_NE(missing.find("none.csv: cannot read"), std::string::npos) << missing;
}

}  // namespace
}  // namespace rovbench
