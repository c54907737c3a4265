// Shared test helpers: matrix comparison with absolute and relative bounds, seeded random states.
#pragma once

#include <gtest/gtest.h>

#include <unistd.h>

#include <atomic>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <functional>
#include <random>
#include <string>

#include "rovbench/analysis/state_space.h"
#include "rovbench/common/errors.h"
#include "rovbench/common/random.h"
#include "rovbench/model/types.h"

namespace rovbench::test {

/// |a - b| <= abs_tol + rel_tol * |b| entry by entry; the message names the first bad entry.
template <typename A, typename B>
::testing::AssertionResult Near(const Eigen::MatrixBase<A>& a, const Eigen::MatrixBase<B>& b, double abs_tol,
                                double rel_tol = 0.0) {
  if (a.rows() != b.rows() || a.cols() != b.cols()) {
    return ::testing::AssertionFailure()
           << "size " << a.rows() << "x" << a.cols() << " vs " << b.rows() << "x" << b.cols();
  }
  for (Eigen::Index i = 0; i < a.rows(); ++i) {
    for (Eigen::Index j = 0; j < a.cols(); ++j) {
      const double x = a(i, j), y = b(i, j);
      if (!(std::abs(x - y) <= abs_tol + rel_tol * std::abs(y))) {
        return ::testing::AssertionFailure() << "entry (" << i << "," << j << "): " << x << " vs " << y
                                             << " (abs_tol " << abs_tol << ", rel_tol " << rel_tol << ")";
      }
    }
  }
  return ::testing::AssertionSuccess();
}

/// The running test's generator, seeded from its full name (FNV-1a of "Suite.Name", parameters
/// included), so that a test draws the same values whatever ran before it in the process (a filter,
/// a shuffle, another test's draws). std::mt19937_64's algorithm is fixed by the standard; the
/// mappings below are the project's own (common/random.h), not <random>'s distributions, whose
/// algorithms differ between standard libraries.
inline std::mt19937_64& Rng() {
  thread_local std::string owner = "?";
  thread_local std::mt19937_64 rng;
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  const std::string name = info ? std::string(info->test_suite_name()) + "." + info->name() : std::string();
  if (name != owner) {
    owner = name;
    std::uint64_t h = 1469598103934665603ull;  // FNV-1a, 64 bits
    for (const unsigned char c : name) h = (h ^ c) * 1099511628211ull;
    rng.seed(h);
  }
  return rng;
}

/// Uniform in (lo, hi): one generator output through OpenUnitInterval.
inline double Uniform(double lo, double hi) { return lo + (hi - lo) * OpenUnitInterval(Rng()()); }

/// A standard normal draw: one generator output through the normal quantile.
inline double Normal() { return NormalQuantile(OpenUnitInterval(Rng()())); }

/// A random state with |position| <= 10 m, |phi|, |theta| <= 1.2 rad, any psi, |nu| <= 2.
inline Vec12 RandomState() {
  Vec12 x;
  for (int i = 0; i < 3; ++i) x(i) = Uniform(-10, 10);
  x(3) = Uniform(-1.2, 1.2);
  x(4) = Uniform(-1.2, 1.2);
  x(5) = Uniform(-3.1, 3.1);
  for (int i = 6; i < 12; ++i) x(i) = Uniform(-2, 2);
  return x;
}

/// A state space with generated names s0.., in0.., out0...
inline StateSpace MakeSs(const MatX& A, const MatX& B, const MatX& C, const MatX& D) {
  StateSpace ss;
  ss.A = A;
  ss.B = B;
  ss.C = C;
  ss.D = D;
  for (Eigen::Index i = 0; i < A.rows(); ++i) ss.states.push_back("s" + std::to_string(i));
  for (Eigen::Index i = 0; i < B.cols(); ++i) ss.inputs.push_back("in" + std::to_string(i));
  for (Eigen::Index i = 0; i < C.rows(); ++i) ss.outputs.push_back("out" + std::to_string(i));
  return ss;
}

/// Entries uniform in [-1, 1] from the seeded generator.
inline MatX RandomMatrix(Eigen::Index rows, Eigen::Index cols) {
  MatX m(rows, cols);
  for (Eigen::Index j = 0; j < cols; ++j) {
    for (Eigen::Index i = 0; i < rows; ++i) m(i, j) = Uniform(-1.0, 1.0);
  }
  return m;
}

/// True under the sanitizer presets (ROVBENCH_TEST_SHORT=1, docs/reliability.md): the few long cases
/// then run a shorter horizon or fewer samples, checking the same property.
inline bool ShortRun() {
  const char* s = std::getenv("ROVBENCH_TEST_SHORT");
  return s != nullptr && *s != '\0' && std::string(s) != "0";
}

/// The message of the InputError `f` throws, or "(no InputError)".
inline std::string ErrorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "(no InputError)";
}

/// `text` contains `part`; the failure message shows both.
inline ::testing::AssertionResult Contains(const std::string& text, const std::string& part) {
  if (text.find(part) != std::string::npos) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure() << "\"" << text << "\" does not contain \"" << part << "\"";
}

/// A fresh directory under the system's temporary one, named by the test, the process and a
/// counter (CTest runs tests in parallel processes), removed with everything in it at the end.
class TempDir {
 public:
  TempDir() {
    static std::atomic<int> counter{0};
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    path_ = std::filesystem::temp_directory_path() /
            ("rovbench_" + std::string(info ? info->name() : "test") + "_" + std::to_string(::getpid()) +
             "_" + std::to_string(counter++));
    std::filesystem::remove_all(path_);
    std::filesystem::create_directories(path_);
  }
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  const std::filesystem::path& path() const { return path_; }
  std::string Path(const std::string& name) const { return (path_ / name).string(); }

 private:
  std::filesystem::path path_;
};

}  // namespace rovbench::test
