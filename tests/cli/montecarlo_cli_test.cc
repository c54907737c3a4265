// rovbench montecarlo, run as a user runs it: exit statuses, the output files and what they hold,
// the same files for any thread count, and no files left behind by a failure.
#include <gtest/gtest.h>

#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "rovbench/study/journal.h"
#include "rovbench/study/uncertainty.h"
#include "run_cli.h"
#include "test_util.h"

namespace fs = std::filesystem;

namespace rovbench {
namespace {

using test::CmdResult;
using test::Contains;
using test::RunCli;

std::string ReadAll(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::vector<std::string> Lines(const std::string& path) {
  std::vector<std::string> out;
  std::ifstream in(path);
  for (std::string line; std::getline(in, line);) out.push_back(line);
  return out;
}

// RFC 4180 cells of one line.
std::vector<std::string> Cells(const std::string& line) {
  std::vector<std::string> cells(1);
  bool quoted = false;
  for (std::size_t i = 0; i < line.size(); ++i) {
    const char c = line[i];
    if (quoted) {
      if (c == '"' && i + 1 < line.size() && line[i + 1] == '"') {
        cells.back() += '"';
        ++i;
      } else if (c == '"') {
        quoted = false;
      } else {
        cells.back() += c;
      }
    } else if (c == '"') {
      quoted = true;
    } else if (c == ',') {
      cells.emplace_back();
    } else {
      cells.back() += c;
    }
  }
  return cells;
}

// A number cell: empty (missing), "inf", or a finite decimal that strtod reads whole.
bool IsNumberCell(const std::string& s) {
  if (s.empty() || s == "inf") return true;
  char* end = nullptr;
  errno = 0;
  const double v = std::strtod(s.c_str(), &end);
  return end == s.c_str() + s.size() && errno == 0 && std::isfinite(v);
}

int FileCount(const fs::path& dir) {
  return static_cast<int>(std::distance(fs::directory_iterator(dir), fs::directory_iterator()));
}

TEST(MonteCarloCli, WritesEveryFileAndTheyParse) {
  test::TempDir dir;
  const std::string out = dir.Path("study");
  const CmdResult r = RunCli(
      "montecarlo --samples 6 --threads 2 --duration 20 --controllers pid-p,pd-gravity "
      "--seed 3 --out " +
      out);
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_TRUE(Contains(r.output, "ok / failed samples"));
  EXPECT_TRUE(Contains(r.output, "position_error_2norm [m s^0.5]"));
  EXPECT_FALSE(Contains(r.output, "[#"));  // no progress bar: stderr is a pipe here
  EXPECT_EQ(FileCount(out), 4);            // the four outputs, no temporaries

  const std::vector<std::string> samples = Lines(out + "/samples.csv");
  ASSERT_EQ(samples.size(), 1u + 6u * 2u);
  const std::vector<std::string> head = Cells(samples[0]);
  ASSERT_GE(head.size(), 5u + 13u + 27u);
  EXPECT_EQ(samples[0].rfind("sample,seed,controller,status,reason,added_mass.u,", 0), 0u) << samples[0];
  EXPECT_EQ(head.size(), 5u + 13u + 27u);  // the default spec's 13 coefficients, 27 metrics
  EXPECT_EQ(head.back(), "max_abs_pitch");
  for (std::size_t i = 1; i < samples.size(); ++i) {
    const std::vector<std::string> c = Cells(samples[i]);
    ASSERT_EQ(c.size(), head.size()) << samples[i];
    const long sample = std::stol(c[0]);
    EXPECT_EQ(sample, static_cast<long>((i - 1) / 2));
    EXPECT_EQ(c[1], std::to_string(SampleSeed(3, static_cast<std::uint64_t>(sample))));
    EXPECT_EQ(c[2], i % 2 == 1 ? "pid-p" : "pd-gravity");
    EXPECT_EQ(c[3], "ok");
    EXPECT_EQ(c[4], "");
    for (std::size_t k = 5; k < c.size(); ++k)
      EXPECT_TRUE(IsNumberCell(c[k])) << head[k] << " = '" << c[k] << "'";
  }
  const std::vector<std::string> summary = Lines(out + "/summary.csv");
  ASSERT_EQ(summary.size(), 1u + 2u * 27u);
  EXPECT_EQ(summary[0], "controller,metric,unit,ok,failed,count,q05,q25,median,q75,q95");
  for (std::size_t i = 1; i < summary.size(); ++i) {
    const std::vector<std::string> c = Cells(summary[i]);
    ASSERT_EQ(c.size(), 11u) << summary[i];
    EXPECT_EQ(c[3], "6");
    EXPECT_EQ(c[4], "0");
    for (std::size_t k = 6; k < c.size(); ++k) EXPECT_TRUE(IsNumberCell(c[k])) << summary[i];
  }
  const std::string md = ReadAll(out + "/summary.md");
  EXPECT_TRUE(Contains(md, "| metric | pid-p: median [5 %, 95 %] | pd-gravity: median [5 %, 95 %] |"));
  EXPECT_TRUE(Contains(md, "| ok / failed samples | 6 / 0 | 6 / 0 |"));
  const std::string png = ReadAll(out + "/boxplots.png");
  EXPECT_GT(png.size(), 10000u);
  EXPECT_EQ(png.substr(0, 4), "\x89PNG");
}

TEST(MonteCarloCli, TheFilesDoNotDependOnTheThreadCount) {
  test::TempDir dir;
  const std::string args =
      "montecarlo --samples 5 --duration 10 --controllers pid-p,backstepping --quiet --seed 9 ";
  const CmdResult one = RunCli(args + "--threads 1 --out " + dir.Path("one"));
  const CmdResult three = RunCli(args + "--threads 3 --out " + dir.Path("three"));
  const CmdResult batch2 = RunCli(args + "--threads 2 --batch 2 --out " + dir.Path("batch2"));
  ASSERT_EQ(one.status, 0) << one.output;
  ASSERT_EQ(three.status, 0) << three.output;
  ASSERT_EQ(batch2.status, 0) << batch2.output;
  EXPECT_TRUE(one.output.empty()) << one.output;  // --quiet
  for (const char* f : {"samples.csv", "summary.csv", "summary.md"}) {
    EXPECT_EQ(ReadAll(dir.Path("one") + "/" + f), ReadAll(dir.Path("three") + "/" + f)) << f;
    EXPECT_EQ(ReadAll(dir.Path("one") + "/" + f), ReadAll(dir.Path("batch2") + "/" + f)) << f;
  }
  // --batch off: the scalar loop, whose last digits differ (docs/batch.md) but whose sample rows and
  // statuses are the same.
  // Without --quiet the run says where the samples ran.
  const CmdResult loud = RunCli("montecarlo --samples 3 --duration 2 --out " + dir.Path("loud"));
  ASSERT_EQ(loud.status, 0) << loud.output;
  EXPECT_TRUE(Contains(loud.output, "3 of 3 samples ran on the SIMD lanes (")) << loud.output;
  const CmdResult off = RunCli(args + "--batch off --out " + dir.Path("off"));
  ASSERT_EQ(off.status, 0) << off.output;
  const std::vector<std::string> a = Lines(dir.Path("one") + "/samples.csv"),
                                 b = Lines(dir.Path("off") + "/samples.csv");
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    const std::vector<std::string> x = Cells(a[i]), y = Cells(b[i]);
    ASSERT_EQ(x.size(), y.size());
    for (std::size_t j = 0; j < x.size(); ++j) {
      if (x[j] == y[j]) continue;
      // Cells that differ are numbers agreeing to 1e-10 relative (PID-P and backstepping barely amplify
      // rounding on the book's task).
      EXPECT_NEAR(std::stod(x[j]), std::stod(y[j]), 1e-10 * std::max(1.0, std::abs(std::stod(y[j]))))
          << "row " << i << ", column " << j;
    }
  }
}

TEST(MonteCarloCli, DefaultsRunTheBookTaskUnderTheDefaultUncertainty) {
  test::TempDir dir;
  const CmdResult r = RunCli("montecarlo --quiet --out " + dir.Path("d"));
  ASSERT_EQ(r.status, 0) << r.output;
  const std::vector<std::string> samples = Lines(dir.Path("d") + "/samples.csv");
  ASSERT_EQ(samples.size(), 101u);  // 100 samples of pid-p
  EXPECT_EQ(Cells(samples[1])[2], "pid-p");
  EXPECT_EQ(Cells(samples[100])[0], "99");
  EXPECT_EQ(Cells(samples[0])[17], "quadratic_damping.r");  // the 13th drawn coefficient
  EXPECT_EQ(Cells(samples[0])[18], "x_iae");
}

TEST(MonteCarloCli, FailedSamplesAreRecordedAndTheRunSucceeds) {
  test::TempDir dir;
  std::ofstream(dir.Path("u.yaml")) << "quadratic_damping.u: {relative_normal: 0.8}\n";
  const CmdResult r = RunCli("montecarlo --samples 40 --duration 5 --uncertainty " + dir.Path("u.yaml") +
                             " --out " + dir.Path("o"));
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_TRUE(Contains(r.output, "failed samples; the first, sample"));
  int failed = 0;
  for (const std::string& line : Lines(dir.Path("o") + "/samples.csv")) {
    const std::vector<std::string> c = Cells(line);
    if (c[3] != "failed") continue;
    ++failed;
    EXPECT_TRUE(Contains(c[4], "draw rejected: quadratic_damping.u"));
    EXPECT_EQ(c[6], "");  // x_iae missing, not "nan"
  }
  EXPECT_GT(failed, 0);
  EXPECT_FALSE(Contains(ReadAll(dir.Path("o") + "/summary.csv"), "nan"));
}

TEST(MonteCarloCli, BadFlagsAndFilesExitWith2AndWriteNothing) {
  test::TempDir dir;
  std::ofstream(dir.Path("bad.yaml"))
      << "added_mass: {relative_uniform: 0.3}\nadded_mas.u: {relative_uniform: 0.1}\n";
  std::ofstream(dir.Path("zero.yaml")) << "linear_damping.p: {relative_uniform: 0.3}\n";
  const std::string out = " --duration 1 --out " + dir.Path("never");
  const std::vector<std::pair<std::string, std::string>> cases{
      {"--samples 0", "--samples: must be >= 1"},
      {"--samples many", "--samples"},
      {"--threads 0", "--threads: must be >= 1"},
      {"--batch 0", "--batch: '0' is not auto, off or a lane count"},
      {"--batch fast", "--batch: 'fast'"},
      {"--seed -1", "--seed"},
      {"--controllers pid-p,nope", "nope"},
      {"--controllers pid-p,pid-p", "'pid-p' is listed twice"},
      {"--controllers pid-p,", "--controllers: empty entry"},
      {"--design maybe", "--design: unknown 'maybe'"},
      {"--uncertainty " + dir.Path("missing.yaml"), "missing.yaml: cannot open"},
      {"--uncertainty " + dir.Path("bad.yaml"), "bad.yaml:2: added_mas.u: unknown parameter"},
      {"--uncertainty " + dir.Path("zero.yaml"), "zero.yaml:1: linear_damping.p: the centre is 0"},
      {"--allocation sideways", "sideways"},
  };
  for (const auto& [flags, message] : cases) {
    const CmdResult r = RunCli("montecarlo " + flags + out);
    EXPECT_EQ(r.status, 2) << flags << ": " << r.output;
    EXPECT_TRUE(Contains(r.output, message)) << flags;
  }
  EXPECT_FALSE(fs::exists(dir.Path("never")));
}

// A write the system refuses is exit status 1 with the path and the reason (errors.h). The four
// files are complete in their temporaries before the first rename, so none of this run appears and
// a previous run's files keep their bytes; the samples stay in the journal, from which --resume
// writes the files without running them again once the fault is gone.
TEST(MonteCarloCli, NoPartialFilesAfterAFailedWrite) {
  test::TempDir dir;
  const std::string out = dir.Path("o");
  const std::string args = "montecarlo --samples 3 --duration 2 --quiet --out " + out;
  // The plot's name is taken by a directory.
  fs::create_directories(out + "/boxplots.png/inside");
  const CmdResult r = RunCli(args);
  EXPECT_EQ(r.status, 1) << r.output;
  EXPECT_TRUE(Contains(r.output, out + "/boxplots.png: cannot write: Is a directory")) << r.output;
  EXPECT_EQ(FileCount(out), 2) << "only the blocking directory and the journal may remain";
  EXPECT_TRUE(fs::exists(out + "/montecarlo.journal"));
  EXPECT_TRUE(fs::exists(out + "/boxplots.png/inside"));
  fs::remove_all(out + "/boxplots.png");
  const CmdResult resumed = RunCli(args + " --resume");
  ASSERT_EQ(resumed.status, 0) << resumed.output;
  EXPECT_EQ(FileCount(out), 4) << "the four files, and the journal removed";
  const std::string old_samples = ReadAll(out + "/samples.csv");

  // The full device behind the plot's name, with the files of the run above in place: they keep
  // their bytes, the link stays a link.
  fs::remove(out + "/boxplots.png");
  fs::create_symlink("/dev/full", out + "/boxplots.png");
  const CmdResult full = RunCli("montecarlo --samples 4 --duration 2 --quiet --out " + out);
  EXPECT_EQ(full.status, 1) << full.output;
  EXPECT_TRUE(Contains(full.output, out + "/boxplots.png: cannot write: No space left on device"))
      << full.output;
  EXPECT_EQ(ReadAll(out + "/samples.csv"), old_samples);
  EXPECT_TRUE(fs::is_symlink(out + "/boxplots.png"));
  EXPECT_EQ(FileCount(out), 5) << "the old files, the link and the journal";

  // A directory where nothing may be created, even by root (sysfs).
  const std::string ro = "/sys/rovbench_mc_" + std::to_string(::getpid());
  const CmdResult denied = RunCli("montecarlo --samples 3 --duration 2 --quiet --out " + ro);
  EXPECT_EQ(denied.status, 1) << denied.output;
  EXPECT_TRUE(Contains(denied.output, ro + ": cannot create the directory: ")) << denied.output;
  EXPECT_FALSE(fs::exists(ro));

  // --out naming a file is refused before anything runs.
  std::ofstream(dir.Path("file")) << "x";
  const CmdResult f = RunCli("montecarlo --samples 3 --duration 2 --quiet --out " + dir.Path("file"));
  EXPECT_EQ(f.status, 2) << f.output;
  EXPECT_EQ(ReadAll(dir.Path("file")), "x");
}

std::vector<std::string> Split(const std::string& args) {
  std::vector<std::string> out;
  std::istringstream in(args);
  for (std::string a; in >> a;) out.push_back(a);
  return out;
}

// SIGINT and SIGTERM during a study: a clean stop with the shell's status (128 + the signal), no
// output file and no temporary, the completed samples in the journal; --resume then ends with the
// files of an uninterrupted run, byte for byte, whatever the thread count of either part. The
// child is signalled once its journal holds a sample (never after a fixed sleep alone); the study
// is long enough (seconds) that it is still running then.
TEST(MonteCarloCli, ASignalStopsCleanlyAndResumeGivesTheSameFiles) {
  struct Case {
    int sig;
    int status;
    const char* name;
    std::string batch;
  };
  for (const Case& c : {Case{SIGINT, 130, "SIGINT", ""}, Case{SIGTERM, 143, "SIGTERM", " --batch off"},
                        Case{SIGTERM, 143, "SIGTERM", ""}, Case{SIGINT, 130, "SIGINT", " --batch off"}}) {
    SCOPED_TRACE(std::string(c.name) + c.batch);
    test::TempDir dir;
    // Batched, a chunk is up to 24 samples here: more samples and longer runs keep the study going for
    // seconds after its first chunk. Scalar, every sample is a chunk.
    const std::string size = c.batch.empty() ? "--samples 96 --duration 200" : "--samples 48 --duration 60";
    const std::string common = "montecarlo " + size + " --controllers pid-p,backstepping --quiet" + c.batch;
    const std::string args = common + " --seed 3";
    const CmdResult ref = RunCli(args + " --threads 2 --out " + dir.Path("ref"));
    ASSERT_EQ(ref.status, 0) << ref.output;

    const std::string out = dir.Path("o"), journal = out + "/montecarlo.journal";
    test::Background child(Split(args + " --threads 1 --out " + out), dir.Path("log"));
    ASSERT_TRUE(child.WaitFor([&] { return CountJournalRecords(journal) >= 1; }, std::chrono::seconds(120)))
        << "the study ended before it could be signalled: " << ReadAll(dir.Path("log"));
    child.Signal(c.sig);
    ASSERT_EQ(child.Wait(std::chrono::seconds(120)), c.status) << ReadAll(dir.Path("log"));
    const std::string log = ReadAll(dir.Path("log"));
    EXPECT_TRUE(Contains(log, std::string("interrupted by ") + c.name)) << log;
    EXPECT_TRUE(Contains(log, "--resume")) << log;
    EXPECT_EQ(FileCount(out), 1) << "only the journal: no output file, no temporary";
    const long kept = CountJournalRecords(journal);
    EXPECT_GE(kept, 1);

    // Other arguments are refused, naming what differs, and the journal is kept.
    const CmdResult other = RunCli(common + " --seed 4 --resume --out " + out);
    EXPECT_EQ(other.status, 2) << other.output;
    EXPECT_TRUE(Contains(other.output, "--seed: '3' in the journal, '4' now")) << other.output;
    EXPECT_EQ(CountJournalRecords(journal), kept);

    const CmdResult resumed = RunCli(args + " --resume --threads 2 --out " + out);
    ASSERT_EQ(resumed.status, 0) << resumed.output;
    for (const char* f : {"samples.csv", "summary.csv", "summary.md", "boxplots.png"})
      EXPECT_EQ(ReadAll(out + "/" + f), ReadAll(dir.Path("ref") + "/" + f)) << f;
    EXPECT_FALSE(fs::exists(journal)) << "a completed run removes its journal";
    EXPECT_EQ(FileCount(out), 4);
  }
  const CmdResult no_out = RunCli("montecarlo --samples 2 --duration 1 --resume");
  EXPECT_EQ(no_out.status, 2) << no_out.output;
  EXPECT_TRUE(Contains(no_out.output, "--resume: needs --out")) << no_out.output;
}

}  // namespace
}  // namespace rovbench
