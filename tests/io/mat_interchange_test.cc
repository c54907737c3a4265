#include "rovbench/io/mat_interchange.h"

#include <fmt/format.h>
#include <gtest/gtest.h>
#include <matio.h>

#include <cmath>
#include <complex>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "rovbench/analysis/linearize.h"
#include "rovbench/common/errors.h"
#include "rovbench/io/vehicle_yaml.h"
#include "rovbench/model/dynamics.h"
#include "test_util.h"

namespace rovbench {
namespace {

namespace fs = std::filesystem;
using test::Contains;
using test::ErrorOf;
using test::TempDir;

// Bit-for-bit equality (so that -0.0 vs +0.0 and a last-bit change both show), entry by entry.
template <typename A, typename B>
::testing::AssertionResult SameBits(const Eigen::MatrixBase<A>& a, const Eigen::MatrixBase<B>& b) {
  if (a.rows() != b.rows() || a.cols() != b.cols()) {
    return ::testing::AssertionFailure()
           << "size " << a.rows() << "x" << a.cols() << " vs " << b.rows() << "x" << b.cols();
  }
  for (Eigen::Index j = 0; j < a.cols(); ++j) {
    for (Eigen::Index i = 0; i < a.rows(); ++i) {
      const double x = a(i, j), y = b(i, j);
      if (std::memcmp(&x, &y, sizeof x) != 0) {
        return ::testing::AssertionFailure() << "entry (" << i << "," << j << "): " << x << " vs " << y;
      }
    }
  }
  return ::testing::AssertionSuccess();
}

void ExpectSameVehicle(const Vehicle& a, const Vehicle& b, bool same_name = true) {
  if (same_name) {
    EXPECT_EQ(a.name, b.name);
  }
  EXPECT_TRUE(
      SameBits(Vec3(a.mass_kg, a.gravity_m_s2, a.weight_N), Vec3(b.mass_kg, b.gravity_m_s2, b.weight_N)));
  EXPECT_TRUE(SameBits(Vec3(a.buoyancy_N, a.thruster_gain, 0), Vec3(b.buoyancy_N, b.thruster_gain, 0)));
  EXPECT_TRUE(SameBits(a.inertia_kg_m2, b.inertia_kg_m2)) << "inertia";
  EXPECT_TRUE(SameBits(a.r_g_m, b.r_g_m)) << "r_G";
  EXPECT_TRUE(SameBits(a.r_b_m, b.r_b_m)) << "r_B";
  EXPECT_TRUE(SameBits(a.added_mass, b.added_mass)) << "M_A";
  EXPECT_TRUE(SameBits(a.linear_damping, b.linear_damping)) << "D_L";
  EXPECT_TRUE(SameBits(a.quadratic_damping, b.quadratic_damping)) << "D_Q";
  EXPECT_TRUE(SameBits(a.thruster_matrix, b.thruster_matrix)) << "T";
  EXPECT_TRUE(SameBits(a.command_min_V, b.command_min_V)) << "umin";
  EXPECT_TRUE(SameBits(a.command_max_V, b.command_max_V)) << "umax";
}

// Everything a vehicle can hold that the benchmark does not: an offset CG, products of inertia, a
// full symmetric M_A and D_L, four thrusters, uneven limits, numbers with long binary expansions.
Vehicle OddVehicle() {
  Vehicle v = BenchmarkVehicle();
  v.name = "odd ROV, Mk 2";
  v.mass_kg = 80.0 / 3.0;
  v.gravity_m_s2 = 9.80665;
  v.weight_N = v.mass_kg * v.gravity_m_s2;
  v.buoyancy_N = v.weight_N * 1.01;
  v.inertia_kg_m2 << 2.5 / 3, -0.01 / 7, 0.02 / 3, -0.01 / 7, 3.38, -0.01, 0.02 / 3, -0.01, 1.73;
  v.r_g_m = Vec3(0.01 / 3, -0.002, 0.05 / 7);
  v.r_b_m = Vec3(-0.001, 0.0005, -0.397 / 3);
  v.added_mass = Vec6(20.392, 53.435, 126.144, 2.802, 13.703, 5.263).asDiagonal();
  v.added_mass(0, 4) = v.added_mass(4, 0) = 1.0 / 3;
  v.added_mass(1, 5) = v.added_mass(5, 1) = -2.0 / 7;
  v.linear_damping = Vec6(3.221, 3.291, 5.682, 0.1, 0.2, 1.0 / 3).asDiagonal();
  v.linear_damping(0, 1) = v.linear_damping(1, 0) = 0.01;
  v.quadratic_damping = Vec6(105.3, 139.6, 273.8, 0, 0, 6.079 / 3).asDiagonal();
  FourThrusterGeometry g;
  g.alpha_m = 0.3 / 7;
  g.beta_rad = 0.7;
  g.gamma_m = 0.2;
  g.delta_m = 0.15;
  g.epsilon_m = 0.05 / 3;
  v.thruster_matrix = FourThrusterConfiguration(g);
  v.thruster_gain = 1.0 / 3;
  v.command_min_V = (VecX(4) << -100, -50, -12.5, -1.0 / 3).finished();
  v.command_max_V = (VecX(4) << 100, 50, 24, 2.0 / 3).finished();
  ValidateVehicle(v, "OddVehicle");  // a test vehicle that the library itself would reject proves nothing
  return v;
}

// Writes variables straight through matio, as MATLAB's save would: the reader must not depend on
// our writer.
class RawMat {
 public:
  explicit RawMat(const std::string& path) : mat_(Mat_CreateVer(path.c_str(), nullptr, MAT_FT_MAT5)) {
    EXPECT_NE(mat_, nullptr) << path;
  }
  ~RawMat() { Mat_Close(mat_); }
  void Double(const char* name, MatX m) {
    size_t dims[2] = {static_cast<size_t>(m.rows()), static_cast<size_t>(m.cols())};
    Put(Mat_VarCreate(name, MAT_C_DOUBLE, MAT_T_DOUBLE, 2, dims, m.data(), MAT_F_DONT_COPY_DATA));
  }
  void Int32(const char* name, std::int32_t x) {
    size_t dims[2] = {1, 1};
    Put(Mat_VarCreate(name, MAT_C_INT32, MAT_T_INT32, 2, dims, &x, MAT_F_DONT_COPY_DATA));
  }
  void Complex(const char* name, double re, double im) {
    size_t dims[2] = {1, 1};
    mat_complex_split_t z = {&re, &im};
    Put(Mat_VarCreate(name, MAT_C_DOUBLE, MAT_T_DOUBLE, 2, dims, &z, MAT_F_COMPLEX | MAT_F_DONT_COPY_DATA));
  }
  void Char(const char* name, std::string text, matio_types type = MAT_T_UINT8) {
    size_t dims[2] = {1, text.size()};
    Put(Mat_VarCreate(name, MAT_C_CHAR, type, 2, dims, text.data(), MAT_F_DONT_COPY_DATA));
  }
  void Cell(const char* name, const std::vector<std::string>& texts) {
    size_t dims[2] = {texts.size(), 1};
    matvar_t* cell = Mat_VarCreate(name, MAT_C_CELL, MAT_T_CELL, 2, dims, nullptr, 0);
    for (size_t i = 0; i < texts.size(); ++i) {
      std::string copy = texts[i];
      size_t d[2] = {1, copy.size()};
      Mat_VarSetCell(cell, static_cast<int>(i),
                     Mat_VarCreate(nullptr, MAT_C_CHAR, MAT_T_UINT8, 2, d, copy.data(), 0));
    }
    Put(cell);
  }

 private:
  void Put(matvar_t* v) {
    ASSERT_NE(v, nullptr);
    EXPECT_EQ(Mat_VarWrite(mat_, v, MAT_COMPRESSION_NONE), 0);
    Mat_VarFree(v);
  }
  mat_t* mat_;
};

// A parameter file as the book's scripts expect it (Sect. 4.1: M, Ma, m, DL, T, W, zb; the
// Simulink model also needs B and DQ), with only the book's names and none of ours: no rg, rb, I,
// g, fT, umin, umax, name. `skip` leaves one variable out.
void PutBookVariables(RawMat& f, const std::string& skip) {
  const Vehicle b = BenchmarkVehicle();
  auto put = [&](const char* name, const MatX& m) {
    if (skip != name) f.Double(name, m);
  };
  put("m", MatX::Constant(1, 1, 75.0));
  put("W", MatX::Constant(1, 1, 735.75));
  put("B", MatX::Constant(1, 1, 735.75));
  put("zb", MatX::Constant(1, 1, -0.397));
  put("M", RigidBodyMass(b));  // rigid body only: the scripts form ML = M - Ma
  put("Ma", MatX(-b.added_mass));
  put("DL", b.linear_damping);
  put("DQ", b.quadratic_damping);
  put("T", b.thruster_matrix);
}

void WriteBookFile(const std::string& path, const std::string& skip = "") {
  RawMat f(path);
  PutBookVariables(f, skip);
}

TEST(MatInterchangeTest, HasMatExtensionIgnoresCase) {
  EXPECT_TRUE(HasMatExtension("rov.mat"));
  EXPECT_TRUE(HasMatExtension("dir.x/ROV.MAT"));
  EXPECT_FALSE(HasMatExtension("rov.yaml"));
  EXPECT_FALSE(HasMatExtension("rov.mat.yaml"));
  EXPECT_FALSE(HasMatExtension("mat"));
}

TEST(MatInterchangeTest, VehicleRoundTripIsBitForBit) {
  TempDir dir;
  for (const Vehicle& v : {BenchmarkVehicle(), OddVehicle()}) {
    const std::string path = dir.Path("v.mat");
    WriteVehicleMat(v, path);
    ExpectSameVehicle(ReadVehicleMat(path), v);
  }
}

TEST(MatInterchangeTest, WrittenFileHasTheBookNamesAndSigns) {
  // What a MATLAB user reads: the script of Sect. 4.1 computes ML = M - Ma and -zb*W from these.
  TempDir dir;
  const std::string path = dir.Path("bench.mat");
  const Vehicle b = BenchmarkVehicle();
  WriteVehicleMat(b, path);
  mat_t* mat = Mat_Open(path.c_str(), MAT_ACC_RDONLY);
  ASSERT_NE(mat, nullptr);
  auto read = [&](const char* name) {
    matvar_t* v = Mat_VarRead(mat, name);
    EXPECT_NE(v, nullptr) << name;
    if (v == nullptr) return MatX();
    EXPECT_EQ(v->class_type, MAT_C_DOUBLE) << name;
    MatX m =
        Eigen::Map<const MatX>(static_cast<const double*>(v->data), static_cast<Eigen::Index>(v->dims[0]),
                               static_cast<Eigen::Index>(v->dims[1]));
    Mat_VarFree(v);
    return m;
  };
  const MatX M = read("M"), Ma = read("Ma"), zb = read("zb"), W = read("W"), m = read("m");
  Mat_Close(mat);
  // Exact: the file holds the doubles themselves, and these are sums and negations of them.
  // Exact up to the sign of zero (M_RB has -0 entries from -m S(r_G)).
  EXPECT_TRUE(test::Near(MatX(M - Ma), MatX(RigidBodyMass(b) + b.added_mass), 0.0))
      << "ML = M - Ma = M_RB + M_A";
  EXPECT_EQ(Ma(0, 0), -20.392);                   // Xudot = Ma(1,1), negative as in the book's SNAME notation
  EXPECT_EQ(m(0, 0) - Ma(2, 2), 75.0 + 126.144);  // the scripts' (m(1) - Zwdot)
  EXPECT_NEAR(-zb(0, 0) * W(0, 0), 292.09, 0.005);  // G_L = -zb W of Eq. 1.99, printed to 2 decimals
}

TEST(MatInterchangeTest, BookOnlyFileReadsAsTheBenchmark) {
  TempDir dir;
  const std::string path = dir.Path("rovmodel75kg.mat");
  WriteBookFile(path);
  const Vehicle v = ReadVehicleMat(path);
  // The defaults (g, f_T, +-100 V) are the book's, r_G comes from M (zero), I from M's corner: every
  // number must be the built-in vehicle's exactly, and the name is the file's stem.
  ExpectSameVehicle(v, BenchmarkVehicle(), /*same_name=*/false);
  EXPECT_EQ(v.name, "rovmodel75kg");
}

TEST(MatInterchangeTest, TolerantForms) {
  // What MATLAB users write by hand: a vector m (the scripts read m(1)), integers, diagonals as
  // rows, a scalar limit, the inertia as Ix, Iy, Iz without M.
  TempDir dir;
  const std::string path = dir.Path("hand.mat");
  const Vehicle b = BenchmarkVehicle();
  {
    RawMat f(path);
    f.Double("m", (MatX(1, 3) << 75, 75, 75).finished());
    f.Double("W", MatX::Constant(1, 1, 735.75));
    f.Double("B", MatX::Constant(1, 1, 735.75));
    f.Double("rb", (MatX(1, 3) << 0, 0, -0.397).finished());
    f.Double("Ix", MatX::Constant(1, 1, 2.51));
    f.Double("Iy", MatX::Constant(1, 1, 3.38));
    f.Double("Iz", MatX::Constant(1, 1, 1.73));
    f.Double("Ma", MatX(-b.added_mass.diagonal().transpose()));
    f.Double("DL", MatX(b.linear_damping.diagonal()));
    f.Double("DQ", MatX(b.quadratic_damping.diagonal().transpose()));
    f.Double("T", b.thruster_matrix);
    f.Int32("fT", 2);
    f.Double("umax", MatX::Constant(1, 1, 24.0));
    f.Double("umin", MatX::Constant(1, 1, -12.0));
    f.Char("name", "hand-made");
    f.Double("unrelated", MatX::Constant(2, 2, 1.0));  // ignored
  }
  const Vehicle v = ReadVehicleMat(path);
  EXPECT_EQ(v.name, "hand-made");
  EXPECT_EQ(v.mass_kg, 75.0);
  EXPECT_EQ(v.thruster_gain, 2.0);
  EXPECT_TRUE(SameBits(v.inertia_kg_m2, Mat3(Vec3(2.51, 3.38, 1.73).asDiagonal())));
  EXPECT_TRUE(SameBits(v.r_b_m, b.r_b_m));
  EXPECT_TRUE(SameBits(v.added_mass, b.added_mass));
  EXPECT_TRUE(SameBits(v.linear_damping, b.linear_damping));
  EXPECT_TRUE(SameBits(v.quadratic_damping, b.quadratic_damping));
  EXPECT_TRUE(SameBits(v.command_max_V, VecX::Constant(6, 24.0)));
  EXPECT_TRUE(SameBits(v.command_min_V, VecX::Constant(6, -12.0)));
}

TEST(MatInterchangeTest, NamesSurviveEveryCharEncoding) {
  TempDir dir;
  // Ours: UTF-16 code units, as MATLAB stores char; outside ASCII and outside the BMP (a surrogate pair).
  Vehicle v = BenchmarkVehicle();
  v.name = "ROV \xc3\xbc \xe2\x82\xac \xf0\x9f\x90\x9f";
  const std::string ours = dir.Path("ours.mat");
  WriteVehicleMat(v, ours);
  EXPECT_EQ(ReadVehicleMat(ours).name, v.name);
  // Other writers: 8-bit characters, and UTF-8 bytes (whose count is not the character count).
  for (const auto& [type, text] : std::vector<std::pair<matio_types, std::string>>{
           {MAT_T_UINT8, "plain"}, {MAT_T_UTF8, "utf8 \xc3\xbc\xe2\x82\xac"}}) {
    const std::string path = dir.Path("theirs.mat");
    {
      RawMat f(path);
      PutBookVariables(f, "");
      f.Char("name", text, type);
    }
    EXPECT_EQ(ReadVehicleMat(path).name, text);
  }
}

TEST(MatInterchangeTest, MissingRequiredVariablesAreNamed) {
  TempDir dir;
  // Each required variable alone (the book's file has no rb, I or rg to fall back on).
  const std::map<std::string, std::string> expected = {
      {"Ma", "Ma: missing"}, {"DL", "DL: missing"}, {"DQ", "DQ: missing"}, {"T", "T: missing"},
      {"W", "W: missing"},   {"B", "B: missing"},   {"zb", "zb: missing"}};
  for (const auto& [skip, message] : expected) {
    const std::string path = dir.Path("no_" + skip + ".mat");
    WriteBookFile(path, skip);
    const std::string e = ErrorOf([&] { ReadVehicleMat(path); });
    EXPECT_TRUE(Contains(e, path + ": " + message)) << skip;
  }
  // Without M, the mass and the inertia need their own variables.
  const std::string path = dir.Path("no_M.mat");
  WriteBookFile(path, "M");
  EXPECT_TRUE(Contains(ErrorOf([&] { ReadVehicleMat(path); }), path + ": I: missing"));
  const std::string path2 = dir.Path("no_M_no_m.mat");
  {
    RawMat f(path2);
    f.Double("W", MatX::Constant(1, 1, 735.75));
  }
  EXPECT_TRUE(Contains(ErrorOf([&] { ReadVehicleMat(path2); }), path2 + ": m: missing"));
}

TEST(MatInterchangeTest, BadVariablesAreNamed) {
  TempDir dir;
  const Vehicle b = BenchmarkVehicle();
  int k = 0;
  // The book's file with `var` replaced (or, for "", extended) by what `bad` writes.
  auto check = [&](const std::string& var, const std::function<void(RawMat&)>& bad,
                   const std::string& message) {
    const std::string path = dir.Path(fmt::format("bad{}.mat", k++));
    {
      RawMat f(path);
      PutBookVariables(f, var);
      bad(f);
    }
    EXPECT_TRUE(Contains(ErrorOf([&] { ReadVehicleMat(path); }), path + ": " + message));
  };
  // The sign convention: an M_A stored as is (positive) instead of -M_A.
  check(
      "Ma", [&](RawMat& f) { f.Double("Ma", b.added_mass); },
      "Ma: diagonal entry (1,1) = 20.392 is positive");
  // Copies that disagree.
  check(
      "m", [](RawMat& f) { f.Double("m", MatX::Constant(1, 1, 80.0)); },
      "M: entry (1,1) = 75 disagrees with 80");
  check(
      "", [](RawMat& f) { f.Double("rb", (MatX(3, 1) << 0, 0, -0.4).finished()); },
      "zb: -0.397 disagrees with rb(3) = -0.4");
  check(
      "", [](RawMat& f) { f.Double("Ix", MatX::Constant(1, 1, 2.6)); },
      "Iy: missing: Ix, Iy and Iz go together");
  // Sizes, classes, values.
  check(
      "T", [&](RawMat& f) { f.Double("T", MatX(b.thruster_matrix.transpose().topRows(4))); },
      "T: must be 6 x n (one column per thruster), got 4x6 (transposed?)");
  check(
      "DL", [](RawMat& f) { f.Double("DL", MatX::Ones(5, 5)); },
      "DL: must be 6x6 (or 6 entries for a diagonal), got 5x5");
  check(
      "W", [](RawMat& f) { f.Char("W", "heavy"); }, "W: must be a full real numeric array");
  check(
      "W", [](RawMat& f) { f.Complex("W", 735.75, 1.0); }, "W: must be real, not complex");
  check(
      "W", [](RawMat& f) { f.Double("W", MatX::Constant(2, 1, 735.75)); },
      "W: must be a scalar (1x1), got 2x1");
  check(
      "DQ",
      [&](RawMat& f) {
        MatX dq = b.quadratic_damping;
        dq(1, 1) = std::nan("");
        f.Double("DQ", dq);
      },
      "DQ: entry (2,2) is nan");
  // The whole-vehicle check, reported in the file's variable names rather than YAML keys.
  check(
      "DL",
      [&](RawMat& f) {
        MatX dl = b.linear_damping;
        dl(0, 0) = -1.0;
        f.Double("DL", dl);
      },
      "DL: must be positive semi-definite");
  check(
      "", [](RawMat& f) { f.Double("umin", MatX::Constant(1, 1, 200.0)); },
      "umin: thruster 1: lower limit 200");
}

TEST(MatInterchangeTest, UnreadableFileIsNamed) {
  TempDir dir;
  const std::string missing = dir.Path("missing.mat");
  EXPECT_TRUE(Contains(ErrorOf([&] { ReadVehicleMat(missing); }), missing + ": cannot open as a MAT file"));
  const std::string text = dir.Path("text.mat");
  std::ofstream(text) << "not a MAT file\n";
  EXPECT_TRUE(Contains(ErrorOf([&] { ReadStateSpaceMat(text); }), text + ": cannot open as a MAT file"));
}

TEST(MatInterchangeTest, WritesAreAtomic) {
  TempDir dir;
  const std::string path = dir.Path("v.mat");
  WriteVehicleMat(BenchmarkVehicle(), path);
  const auto size = fs::file_size(path);
  Vehicle broken = BenchmarkVehicle();
  broken.mass_kg = -1.0;
  // An invalid vehicle is refused before any byte is written: the old file stays, nothing else appears.
  EXPECT_TRUE(Contains(ErrorOf([&] { WriteVehicleMat(broken, path); }), path + ": mass_kg"));
  EXPECT_EQ(fs::file_size(path), size);
  EXPECT_EQ(std::distance(fs::directory_iterator(dir.path()), fs::directory_iterator()), 1);
  const std::string nowhere = dir.Path("no/such/dir/v.mat");
  EXPECT_NE(ErrorOf([&] { WriteVehicleMat(BenchmarkVehicle(), nowhere); }), "(no InputError)");
  EXPECT_FALSE(fs::exists(nowhere));
}

TEST(MatInterchangeTest, LoadVehicleAndPatchesReadMatFiles) {
  TempDir dir;
  const Vehicle odd = OddVehicle();
  const std::string mat = dir.Path("odd.mat");
  WriteVehicleMat(odd, mat);
  ExpectSameVehicle(LoadVehicle(mat), odd);
  EXPECT_FALSE(ReadVehiclePatch(mat).has_value());
  // A patch may name a MAT base (what `identify --vehicle odd.mat --out est.yaml` writes).
  const std::string patch = dir.Path("est.yaml");
  std::ofstream(patch) << "base: odd.mat\npatch:\n  linear_damping_si: {w: 7.5}\n";
  Vehicle expected = odd;
  expected.linear_damping(2, 2) = 7.5;
  ExpectSameVehicle(LoadVehicle(patch), expected);
}

TEST(MatInterchangeTest, StateSpaceRoundTripIsBitForBit) {
  TempDir dir;
  const Model model = MakeModel(BenchmarkVehicle());
  Vec12 x0 = Vec12::Zero();
  x0(6) = 0.3;
  x0(3) = 0.1;
  StateSpace ss = LinearizeFull(model, x0, VecX::Constant(6, 1.0 / 3));
  ss.C = ss.C.topRows(7).eval();  // a non-square C and a non-zero D so that no block is the default
  ss.D = MatX::Constant(7, 6, 1.0 / 7);
  ss.outputs.resize(7);
  ss.outputs[6] = "";  // an empty name survives too
  for (double Ts : {0.0, 0.05}) {
    ss.sample_time_s = Ts;
    const std::string path = dir.Path("lin.mat");
    WriteStateSpaceMat(ss, path);
    const StateSpace back = ReadStateSpaceMat(path);
    EXPECT_TRUE(SameBits(back.A, ss.A));
    EXPECT_TRUE(SameBits(back.B, ss.B));
    EXPECT_TRUE(SameBits(back.C, ss.C));
    EXPECT_TRUE(SameBits(back.D, ss.D));
    EXPECT_EQ(back.states, ss.states);
    EXPECT_EQ(back.inputs, ss.inputs);
    EXPECT_EQ(back.outputs, ss.outputs);
    EXPECT_EQ(back.sample_time_s, Ts);
  }
}

TEST(MatInterchangeTest, StateSpaceFromMatlab) {
  TempDir dir;
  // [A,B,C,D] = ssdata(sys); save lin.mat A B C D  -- no names, no Ts.
  const std::string bare = dir.Path("bare.mat");
  {
    RawMat f(bare);
    f.Double("A", (MatX(2, 2) << 0, 1, -2, -3).finished());
    f.Double("B", (MatX(2, 1) << 0, 1).finished());
    f.Double("C", (MatX(1, 2) << 1, 0).finished());
    f.Double("D", MatX::Zero(1, 1));
  }
  const StateSpace ss = ReadStateSpaceMat(bare);
  EXPECT_EQ(ss.states, (std::vector<std::string>{"x1", "x2"}));
  EXPECT_EQ(ss.inputs, (std::vector<std::string>{"u1"}));
  EXPECT_EQ(ss.outputs, (std::vector<std::string>{"y1"}));
  EXPECT_EQ(ss.sample_time_s, 0.0);
  EXPECT_EQ(ss.A(1, 0), -2.0);

  auto with = [&](const std::string& name, const std::function<void(RawMat&)>& extra, bool with_d = true) {
    const std::string path = dir.Path(name);
    RawMat f(path);
    f.Double("A", MatX::Identity(2, 2));
    f.Double("B", MatX::Ones(2, 1));
    f.Double("C", MatX::Ones(1, 2));
    if (with_d) f.Double("D", MatX::Zero(1, 1));
    extra(f);
    return path;
  };
  std::string p = with("names.mat", [](RawMat& f) { f.Cell("StateName", {"a", "b", "c"}); });
  EXPECT_TRUE(Contains(ErrorOf([&] { ReadStateSpaceMat(p); }), p + ": StateName: 3 names for 2 states"));
  p = with("names2.mat", [](RawMat& f) { f.Char("InputName", "u"); });
  EXPECT_TRUE(Contains(ErrorOf([&] { ReadStateSpaceMat(p); }), p + ": InputName: must be a cell array"));
  p = with("ts.mat", [](RawMat& f) { f.Double("Ts", MatX::Constant(1, 1, -1.0)); });
  EXPECT_TRUE(Contains(ErrorOf([&] { ReadStateSpaceMat(p); }), p + ": Ts: -1 is negative"));
  p = with(
      "nod.mat", [](RawMat&) {}, /*with_d=*/false);
  EXPECT_TRUE(Contains(ErrorOf([&] { ReadStateSpaceMat(p); }), p + ": D: missing"));
  p = with(
      "sized.mat", [](RawMat& f) { f.Double("D", MatX::Zero(2, 2)); }, /*with_d=*/false);
  EXPECT_TRUE(
      Contains(ErrorOf([&] { ReadStateSpaceMat(p); }), p + ": state-space model: D is 2x2, expected 1x1"));
}

}  // namespace
}  // namespace rovbench
