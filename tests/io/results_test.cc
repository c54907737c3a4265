#include "rovbench/io/results.h"

#include <algorithm>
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
#include <matio.h>
#include <unistd.h>

#include "rovbench/common/errors.h"
#include "rovbench/io/atomic_file.h"
#include "rovbench/report/plot.h"

// The CSV writers' shared helper is private to src/io; its error path is tested here directly.
#include "../../src/io/csv_util.h"

namespace rovbench {
namespace {

namespace fs = std::filesystem;

constexpr int kN = 5;
constexpr int kCmd = 6;

// Values with long binary expansions (thirds, sevenths) and signs, so that a lossy format shows.
SimulationResult MakeResult() {
  SimulationResult r;
  r.t.resize(kN);
  r.states.resize(12, kN);
  r.commands.resize(kCmd, kN);
  for (int k = 0; k < kN; ++k) {
    r.t(k) = 0.1 * k;
    for (int i = 0; i < 12; ++i) r.states(i, k) = (i + 1) / 3.0 + k / 7.0 - (i % 2 ? 1e-9 * k : 2.5);
    for (int j = 0; j < kCmd; ++j) r.commands(j, k) = (j - 2.5) * (k + 1) / 11.0;
  }
  r.states(5, 3) = -0.0;
  r.states(6, 4) = 1e-300;
  return r;
}

std::string ReadAll(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

std::vector<std::string> Listing(const fs::path& dir) {
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(dir)) names.push_back(e.path().filename().string());
  return names;
}

bool SameBits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

class ResultsTest : public ::testing::Test {
 protected:
  void SetUp() override {
    static std::atomic<int> counter{0};
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = fs::temp_directory_path() / ("rovbench_results_test_" + std::string(info->name()) + "_" +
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

  fs::path dir_;
};

TEST_F(ResultsTest, CsvRoundTripIsExact) {
  const SimulationResult r = MakeResult();
  WriteResultCsv(r, Path("run.csv"));
  const SimulationResult back = ReadResultCsv(Path("run.csv"));
  ASSERT_EQ(back.t.size(), kN);
  ASSERT_EQ(back.states.rows(), 12);
  ASSERT_EQ(back.states.cols(), kN);
  ASSERT_EQ(back.commands.rows(), kCmd);
  ASSERT_EQ(back.commands.cols(), kN);
  for (int k = 0; k < kN; ++k) {
    EXPECT_TRUE(SameBits(back.t(k), r.t(k))) << k;
    for (int i = 0; i < 12; ++i) EXPECT_TRUE(SameBits(back.states(i, k), r.states(i, k))) << i << "," << k;
    for (int j = 0; j < kCmd; ++j) {
      EXPECT_TRUE(SameBits(back.commands(j, k), r.commands(j, k))) << j << "," << k;
    }
  }
  EXPECT_EQ(Listing(dir_), std::vector<std::string>{"run.csv"});
}

TEST_F(ResultsTest, CsvHeaderAndLayout) {
  WriteResult(MakeResult(), Path("run.CSV"));  // extension is case-insensitive
  std::istringstream in(ReadAll(dir_ / "run.CSV"));
  std::string line;
  ASSERT_TRUE(std::getline(in, line));
  EXPECT_EQ(line, "t,x,y,z,phi,theta,psi,u,v,w,p,q,r,u1,u2,u3,u4,u5,u6");
  ASSERT_TRUE(std::getline(in, line));
  EXPECT_EQ(line.substr(0, 2), "0,");
  EXPECT_EQ(std::count(line.begin(), line.end(), ','), 12 + kCmd);
  int rows = 1;
  while (std::getline(in, line)) ++rows;
  EXPECT_EQ(rows, kN);
}

TEST_F(ResultsTest, CsvWithoutCommands) {
  SimulationResult r = MakeResult();
  r.commands.resize(0, kN);
  WriteResultCsv(r, Path("run.csv"));
  std::istringstream in(ReadAll(dir_ / "run.csv"));
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line, "t,x,y,z,phi,theta,psi,u,v,w,p,q,r");
  const SimulationResult back = ReadResultCsv(Path("run.csv"));
  EXPECT_EQ(back.commands.rows(), 0);
  EXPECT_EQ(back.commands.cols(), kN);
  EXPECT_EQ(back.states, r.states);
}

TEST_F(ResultsTest, CsvReaderIgnoresExtraColumnsAndCrLf) {
  std::string text = "t,x,y,z,phi,theta,psi,u,v,w,p,q,r,u1,u2,note\r\n";
  text += "0,1,2,3,4,5,6,7,8,9,10,11,12,-1,-2,a\r\n";
  text += "0.5,1,2,3,4,5,6,7,8,9,10,11,12.25,1e-3,2E2,b\r\n";
  WriteText("extra.csv", text);
  const SimulationResult r = ReadResultCsv(Path("extra.csv"));
  ASSERT_EQ(r.samples(), 2);
  ASSERT_EQ(r.commands.rows(), 2);
  EXPECT_EQ(r.t(1), 0.5);
  EXPECT_EQ(r.states(11, 1), 12.25);
  EXPECT_EQ(r.commands(0, 1), 1e-3);
  EXPECT_EQ(r.commands(1, 1), 200.0);
}

TEST_F(ResultsTest, MatFileHasBookVariables) {
  const SimulationResult r = MakeResult();
  WriteResult(r, Path("run.mat"));
  EXPECT_EQ(Listing(dir_), std::vector<std::string>{"run.mat"});

  mat_t* mat = Mat_Open(Path("run.mat").c_str(), MAT_ACC_RDONLY);
  ASSERT_NE(mat, nullptr);
  EXPECT_EQ(Mat_GetVersion(mat), MAT_FT_MAT5);
  struct Expected {
    const char* name;
    MatX value;
  };
  const std::vector<Expected> expected = {{"t", r.t},
                                          {"eout", r.states.topRows(6).transpose()},
                                          {"bout", r.states.bottomRows(6).transpose()},
                                          {"u", r.commands.transpose()}};
  for (const auto& e : expected) {
    SCOPED_TRACE(e.name);
    matvar_t* var = Mat_VarRead(mat, e.name);
    ASSERT_NE(var, nullptr);
    EXPECT_EQ(var->class_type, MAT_C_DOUBLE);
    ASSERT_EQ(var->rank, 2);
    EXPECT_EQ(var->dims[0], static_cast<size_t>(kN));
    EXPECT_EQ(var->dims[1], static_cast<size_t>(e.value.cols()));
    if (var->dims[0] == static_cast<size_t>(e.value.rows()) &&
        var->dims[1] == static_cast<size_t>(e.value.cols())) {
      const double* data = static_cast<const double*>(var->data);
      // MATLAB is column-major: element (k, j) is at k + j * rows.
      for (Eigen::Index j = 0; j < e.value.cols(); ++j) {
        for (Eigen::Index k = 0; k < e.value.rows(); ++k) {
          EXPECT_TRUE(SameBits(data[k + j * e.value.rows()], e.value(k, j))) << k << "," << j;
        }
      }
    }
    Mat_VarFree(var);
  }
  Mat_Close(mat);
  EXPECT_EQ(expected[1].value(3, 5), r.states(5, 3));  // eout(k, :) is eta at sample k
}

TEST_F(ResultsTest, UnknownExtensionIsInputErrorNamingPath) {
  const std::string path = Path("run.txt");
  try {
    WriteResult(MakeResult(), path);
    FAIL() << "no exception";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find(".csv"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find(".mat"), std::string::npos) << e.what();
  }
  EXPECT_THROW(WriteResult(MakeResult(), Path("run")), InputError);
  EXPECT_TRUE(Listing(dir_).empty());
}

TEST_F(ResultsTest, MissingDirectoryIsInputError) {
  const std::string path = Path("no_such_dir/run.csv");
  for (const std::string& p : {path, Path("no_such_dir/run.mat")}) {
    try {
      WriteResult(MakeResult(), p);
      FAIL() << "no exception";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(p), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("cannot write"), std::string::npos) << e.what();
    }
  }
  EXPECT_THROW(PlotOpenLoop(MakeResult(), Path("no_such_dir/run.png"), "x"), InputError);
  EXPECT_FALSE(fs::exists(dir_ / "no_such_dir"));
  EXPECT_TRUE(Listing(dir_).empty());
}

TEST_F(ResultsTest, NonFiniteValueIsRunErrorAndWritesNothing) {
  SimulationResult r = MakeResult();
  r.states(4, 2) = std::numeric_limits<double>::quiet_NaN();  // theta at t = 0.2
  for (const std::string name : {"run.csv", "run.mat", "run.png"}) {
    SCOPED_TRACE(name);
    try {
      if (name == "run.png") {
        PlotOpenLoop(r, Path(name), "nan");
      } else {
        WriteResult(r, Path(name));
      }
      FAIL() << "no exception";
    } catch (const RunError& e) {
      const std::string what = e.what();
      EXPECT_NE(what.find("theta"), std::string::npos) << what;
      EXPECT_NE(what.find("t = 0.2"), std::string::npos) << what;
    }
  }
  SimulationResult c = MakeResult();
  c.commands(kCmd - 1, 0) = -std::numeric_limits<double>::infinity();
  try {
    WriteResultCsv(c, Path("run.csv"));
    FAIL() << "no exception";
  } catch (const RunError& e) {
    EXPECT_NE(std::string(e.what()).find("u6"), std::string::npos) << e.what();
  }
  EXPECT_TRUE(Listing(dir_).empty());
}

TEST_F(ResultsTest, FailedWriterLeavesTargetAndNoTemp) {
  WriteText("keep.csv", "old");
  EXPECT_THROW(WriteFileAtomically(Path("keep.csv"),
                                   [](const std::string& tmp) {
                                     std::ofstream(tmp) << "partial";
                                     throw RunError("boom");
                                   }),
               RunError);
  EXPECT_EQ(ReadAll(dir_ / "keep.csv"), "old");
  EXPECT_EQ(Listing(dir_), std::vector<std::string>{"keep.csv"});

  // A successful write replaces the old file.
  WriteResultCsv(MakeResult(), Path("keep.csv"));
  EXPECT_EQ(ReadResultCsv(Path("keep.csv")).samples(), kN);
  EXPECT_EQ(Listing(dir_), std::vector<std::string>{"keep.csv"});
}

// The common write path (atomic_file.h, and csvutil::WriteBytes under the CSV writers) on writes the
// system refuses: IoError (exit status 1) "PATH: cannot write: REASON", no temporary left next to the
// output or in the temporary directory, nothing there destroyed. The faults are ones the kernel
// imposes on root too (the tests may run as root): /dev/full, sysfs, a directory in the file's place.
TEST_F(ResultsTest, WriteFaultsAreIoErrorsNamingThePathAndTheReason) {
  const std::string tag = std::to_string(::getpid());
  auto io_error = [](const std::function<void()>& f) {
    try {
      f();
    } catch (const IoError& e) {
      return std::string(e.what());
    } catch (const std::exception& e) {
      return std::string("not an IoError: ") + e.what();
    }
    return std::string("no error");
  };
  auto temps = [&] {
    int n = 0;
    for (const auto& e : fs::directory_iterator(fs::temp_directory_path()))
      n += e.path().filename().string().rfind("rovbench.full" + tag, 0) == 0 ? 1 : 0;
    return n;
  };
  // A link to the full device: every writer meets ENOSPC; the link and the device stay.
  const std::string full = Path("full" + tag + ".csv");
  fs::create_symlink("/dev/full", full);
  for (const std::string ext : {".csv", ".mat", ".txt"}) {
    const std::string p = Path("full" + tag + ext);
    if (ext != ".csv") fs::create_symlink("/dev/full", p);
    const std::string e = io_error([&] {
      if (ext == ".txt") {
        WriteTextAtomically(p, std::string(100000, 'x'));
      } else {
        WriteResult(MakeResult(), p);
      }
    });
    EXPECT_EQ(e, p + ": cannot write: No space left on device") << ext;
    EXPECT_TRUE(fs::is_symlink(p));
    EXPECT_EQ(fs::read_symlink(p), "/dev/full");
  }
  EXPECT_TRUE(fs::is_character_file("/dev/full"));
  EXPECT_EQ(temps(), 0);
  EXPECT_EQ(Listing(dir_).size(), 3u) << "only the three links";

  // A directory in the file's place: EISDIR, the directory and its content untouched.
  fs::create_directories(Path("d.csv/inside"));
  EXPECT_EQ(io_error([&] { WriteResultCsv(MakeResult(), Path("d.csv")); }),
            Path("d.csv") + ": cannot write: Is a directory");
  EXPECT_TRUE(fs::is_directory(Path("d.csv/inside")));

  // sysfs refuses to create files, even for root (EACCES; EROFS where it is mounted read-only).
  const std::string sys = "/sys/rovbench_results_" + tag + ".csv";
  const std::string e = io_error([&] { WriteResultCsv(MakeResult(), sys); });
  EXPECT_TRUE(e == sys + ": cannot write: Permission denied" ||
              e == sys + ": cannot write: Read-only file system")
      << e;
  EXPECT_FALSE(fs::exists(sys));

  // A device that accepts writes is written, not replaced; a link to a file is written through.
  WriteTextAtomically("/dev/null", "discarded");
  EXPECT_TRUE(fs::is_character_file("/dev/null"));
  WriteText("target.csv", "old");
  fs::create_symlink(Path("target.csv"), Path("link.csv"));
  WriteResultCsv(MakeResult(), Path("link.csv"));
  EXPECT_TRUE(fs::is_symlink(Path("link.csv")));
  EXPECT_EQ(ReadResultCsv(Path("target.csv")).samples(), kN);
  for (const std::string& name : Listing(dir_)) EXPECT_EQ(name.find(".tmp."), std::string::npos) << name;
}

// The writers of a temporary (csvutil::WriteBytes under the CSV writers, WriteTextToTemporary under
// the text ones) report a refused write as IoError naming the user's path, not the temporary: at
// fopen (a missing directory), at fwrite or at fclose (the full device, where the flush fails).
TEST_F(ResultsTest, TemporaryWritersReportTheSystemsReasonAsIoError) {
  fmt::memory_buffer buf;
  fmt::format_to(std::back_inserter(buf), "{}", std::string(200000, 'x'));
  const std::string user = Path("run.csv");
  auto message = [](const std::function<void()>& f) {
    try {
      f();
    } catch (const IoError& e) {
      return std::string(e.what());
    }
    return std::string("no IoError");
  };
  EXPECT_EQ(message([&] { csvutil::WriteBytes("/dev/full", user, buf); }),
            user + ": cannot write: No space left on device");
  EXPECT_EQ(message([&] { csvutil::WriteBytes(Path("none/t.tmp"), user, buf); }),
            user + ": cannot write: No such file or directory");
  EXPECT_EQ(message([&] { WriteTextToTemporary("/dev/full", user, "x"); }),
            user + ": cannot write: No space left on device");
  EXPECT_TRUE(Listing(dir_).empty());
}

TEST_F(ResultsTest, MalformedCsvErrorsNameFileAndLine) {
  const std::string header = "t,x,y,z,phi,theta,psi,u,v,w,p,q,r,u1\n";
  const std::string row0 = "0,1,2,3,4,5,6,7,8,9,10,11,12,0.5\n";
  struct Case {
    const char* name;
    std::string text;
    const char* where;
    const char* what;
  };
  const std::vector<Case> cases = {
      {"bad_number", header + row0 + "0.1,1,2,3,4,5,6,7,8,9,10,11,1x2,0.5\n", ":3:", "1x2"},
      {"empty_cell", header + row0 + "0.1,1,2,3,4,5,6,7,,9,10,11,12,0.5\n", ":3:", "not a number"},
      {"plus_garbage", header + "0,1,2,3,4,5,6,7,8,9,10,11,12,0.5 V\n", ":2:", "not a number"},
      {"columns", header + row0 + "0.1,1,2,3\n", ":3:", "columns"},
      {"time", header + row0 + row0, ":3:", "increase"},
      {"nan", header + "0,1,2,3,4,nan,6,7,8,9,10,11,12,0.5\n", ":2:", "non-finite"},
      {"inf", header + row0 + "1,1,2,3,4,5,6,7,8,9,10,11,12,inf\n", ":3:", "non-finite"},
      {"header", "t,x,y,z,roll,theta,psi,u,v,w,p,q,r\n", ":1:", "phi"},
      {"short_header", "t,x,y\n", ":1:", "z"},
      {"command_order", "t,x,y,z,phi,theta,psi,u,v,w,p,q,r,u2\n", ":1:", "u1"},
      {"empty", "", ":1:", "empty"},
  };
  for (const auto& c : cases) {
    SCOPED_TRACE(c.name);
    const std::string path = Path(std::string(c.name) + ".csv");
    WriteText(std::string(c.name) + ".csv", c.text);
    try {
      ReadResultCsv(path);
      FAIL() << "no exception";
    } catch (const InputError& e) {
      const std::string what = e.what();
      EXPECT_NE(what.find(path + c.where), std::string::npos) << what;
      EXPECT_NE(what.find(c.what), std::string::npos) << what;
    }
  }
  EXPECT_THROW(ReadResultCsv(Path("missing.csv")), InputError);
}

void ExpectPng(const fs::path& p) {
  const std::string bytes = ReadAll(p);
  ASSERT_GT(bytes.size(), 10u * 1024u) << p;
  EXPECT_EQ(bytes.substr(0, 8), std::string("\x89PNG\r\n\x1a\n", 8)) << p;
}

TEST_F(ResultsTest, PlotOpenLoopWritesPng) {
  SimulationResult r;
  const int n = 200;
  r.t = VecX::LinSpaced(n, 0.0, 20.0);
  r.states.resize(12, n);
  r.commands.resize(kCmd, n);
  r.commands.setZero();
  for (int k = 0; k < n; ++k) {
    for (int i = 0; i < 12; ++i) r.states(i, k) = (i + 1) * std::sin(0.1 * (i + 1) * r.t(k));
  }
  r.states.row(1).setConstant(5.0);  // flat, non-zero
  r.states.row(3).setZero();         // flat zero
  r.states.row(8).setConstant(-1e-3);
  PlotOpenLoop(r, Path("run.png"), "Open loop #1: test");
  ExpectPng(dir_ / "run.png");
  EXPECT_EQ(Listing(dir_), std::vector<std::string>{"run.png"});
}

TEST_F(ResultsTest, PlotOpenLoopSingleSampleAndFlat) {
  SimulationResult r = MakeResult();
  r.states.setZero();
  PlotOpenLoop(r, Path("flat.png"), "all flat");
  ExpectPng(dir_ / "flat.png");

  SimulationResult one;
  one.t = VecX::Constant(1, 0.0);
  one.states = MatX::Constant(12, 1, 0.25);
  one.commands = MatX::Zero(kCmd, 1);
  PlotOpenLoop(one, Path("one.png"), "one sample");
  ExpectPng(dir_ / "one.png");

  SimulationResult none;
  none.states.resize(12, 0);
  EXPECT_THROW(PlotOpenLoop(none, Path("none.png"), "empty"), RunError);
  EXPECT_FALSE(fs::exists(dir_ / "none.png"));
}

}  // namespace
}  // namespace rovbench
