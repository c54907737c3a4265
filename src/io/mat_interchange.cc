#include "rovbench/io/mat_interchange.h"

#include <fmt/format.h>
#include <matio.h>

#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "mat_util.h"
#include "rovbench/common/errors.h"
#include "rovbench/io/atomic_file.h"

namespace rovbench {

namespace {

// The relative agreement asked of two variables that state the same number (m and M(1,1), ...):
// far above the rounding of any product MATLAB forms (m * rg), far below any intended edit.
constexpr double kAgreementTol = 1e-9;

struct VarFree {
  void operator()(matvar_t* v) const { Mat_VarFree(v); }
};
using VarPtr = std::unique_ptr<matvar_t, VarFree>;

[[noreturn]] void Fail(const std::string& path, const std::string& var, const std::string& why) {
  throw InputError(fmt::format("{}: {}: {}", path, var, why));
}

std::string Dims(const matvar_t* v) {
  std::string s;
  for (int i = 0; i < v->rank; ++i) s += fmt::format("{}{}", i ? "x" : "", v->dims[i]);
  return s;
}

// ---- Text ---------------------------------------------------------------------------------------

// UTF-8 to UTF-16 code units; a malformed or truncated sequence gives U+FFFD for its first byte.
std::vector<std::uint16_t> Utf8ToUtf16(const std::string& text) {
  std::vector<std::uint16_t> out;
  const auto* s = reinterpret_cast<const unsigned char*>(text.data());
  const size_t n = text.size();
  size_t i = 0;
  while (i < n) {
    const unsigned lead = s[i];
    const size_t extra = lead < 0x80             ? 0
                         : (lead & 0xE0) == 0xC0 ? 1
                         : (lead & 0xF0) == 0xE0 ? 2
                         : (lead & 0xF8) == 0xF0 ? 3
                                                 : 4;  // a continuation byte or 0xF8..0xFF: invalid
    std::uint32_t c = extra == 0 ? lead : lead & (0x3Fu >> extra);
    bool ok = extra < 4 && i + extra < n;
    for (size_t k = 1; ok && k <= extra; ++k) {
      ok = (s[i + k] & 0xC0) == 0x80;
      c = (c << 6) | (s[i + k] & 0x3Fu);
    }
    if (!ok) {
      out.push_back(0xFFFD);
      ++i;
      continue;
    }
    i += extra + 1;
    if (c >= 0x10000) {
      c -= 0x10000;
      out.push_back(static_cast<std::uint16_t>(0xD800 + (c >> 10)));
      out.push_back(static_cast<std::uint16_t>(0xDC00 + (c & 0x3FF)));
    } else {
      out.push_back(static_cast<std::uint16_t>(c));
    }
  }
  return out;
}

// ---- Writing ------------------------------------------------------------------------------------

// Writes into an open file; every failure names the target path (not the temporary file).
class MatWriter {
 public:
  MatWriter(mat_t* mat, std::string path) : mat_(mat), path_(std::move(path)) {}

  // Matlab's arrays are column-major like Eigen's default, so the data go to matio as they are.
  void Matrix(const char* name, MatX data) {
    size_t dims[2] = {static_cast<size_t>(data.rows()), static_cast<size_t>(data.cols())};
    Write(name, Mat_VarCreate(name, MAT_C_DOUBLE, MAT_T_DOUBLE, 2, dims, data.data(), MAT_F_DONT_COPY_DATA));
  }
  void Scalar(const char* name, double x) { Matrix(name, MatX::Constant(1, 1, x)); }

  void String(const char* name, const std::string& text) { Write(name, CharRow(name, text)); }

  // An N x 1 cell array of char rows: MATLAB's cellstr, what ss(...) takes as StateName etc.
  void Strings(const char* name, const std::vector<std::string>& texts) {
    size_t dims[2] = {texts.size(), 1};
    matvar_t* cell = Mat_VarCreate(name, MAT_C_CELL, MAT_T_CELL, 2, dims, nullptr, 0);
    if (cell == nullptr) Cannot(name);
    for (size_t i = 0; i < texts.size(); ++i) {
      matvar_t* element = CharRow(nullptr, texts[i]);
      if (element == nullptr) {
        Mat_VarFree(cell);
        Cannot(name);
      }
      Mat_VarSetCell(cell, static_cast<int>(i), element);  // the cell owns it from here
    }
    Write(name, cell);
  }

 private:
  // UTF-16 code units, so that the dimensions count characters (UTF-8 bytes would not). Tagged
  // miUINT16, as MATLAB writes char, when the text is ASCII; else miUTF16, which scipy.io also
  // decodes as UTF-16 (it reads miUINT16 text as 8-bit by default). matio copies the data.
  static matvar_t* CharRow(const char* name, const std::string& text) {
    std::vector<std::uint16_t> units = Utf8ToUtf16(text);
    const bool ascii = std::all_of(units.begin(), units.end(), [](std::uint16_t u) { return u < 0x80; });
    size_t dims[2] = {1, units.size()};
    return Mat_VarCreate(name, MAT_C_CHAR, ascii ? MAT_T_UINT16 : MAT_T_UTF16, 2, dims,
                         units.empty() ? nullptr : units.data(), 0);
  }
  [[noreturn]] void Cannot(const char* name) const {
    throw IoError(fmt::format("{}: cannot write: matio cannot create '{}'", path_, name));
  }
  void Write(const char* name, matvar_t* var) {
    if (var == nullptr) Cannot(name);
    const int status = Mat_VarWrite(mat_, var, MAT_COMPRESSION_ZLIB);
    Mat_VarFree(var);
    if (status != 0) throw IoError(fmt::format("{}: cannot write: matio failed to write '{}'", path_, name));
  }

  mat_t* mat_;
  std::string path_;
};

// Creates the file next to `path`, lets `fill` write the variables, closes it and renames it.
template <typename Fill>
void WriteMatFile(const std::string& path, const Fill& fill) {
  WriteFileAtomically(path, [&](const std::string& tmp) {
    mat_t* mat = Mat_CreateVer(tmp.c_str(), nullptr, MAT_FT_MAT5);
    if (mat == nullptr) throw IoError(fmt::format("{}: cannot write: matio cannot create the file", path));
    try {
      MatWriter w(mat, path);
      fill(w);
    } catch (...) {
      Mat_Close(mat);
      throw;
    }
    if (Mat_Close(mat) != 0) throw IoError(fmt::format("{}: cannot write: matio failed to close", path));
  });
}

// ---- Reading ------------------------------------------------------------------------------------

// UTF-16 code units (MATLAB's char) to UTF-8; unpaired surrogates become U+FFFD.
std::string Utf16ToUtf8(const std::uint16_t* units, size_t n) {
  std::string out;
  auto put = [&](std::uint32_t c) {
    if (c < 0x80) {
      out += static_cast<char>(c);
    } else if (c < 0x800) {
      out += static_cast<char>(0xC0 | (c >> 6));
      out += static_cast<char>(0x80 | (c & 0x3F));
    } else if (c < 0x10000) {
      out += static_cast<char>(0xE0 | (c >> 12));
      out += static_cast<char>(0x80 | ((c >> 6) & 0x3F));
      out += static_cast<char>(0x80 | (c & 0x3F));
    } else {
      out += static_cast<char>(0xF0 | (c >> 18));
      out += static_cast<char>(0x80 | ((c >> 12) & 0x3F));
      out += static_cast<char>(0x80 | ((c >> 6) & 0x3F));
      out += static_cast<char>(0x80 | (c & 0x3F));
    }
  };
  for (size_t i = 0; i < n; ++i) {
    const std::uint32_t u = units[i];
    if (u >= 0xD800 && u < 0xDC00 && i + 1 < n && units[i + 1] >= 0xDC00 && units[i + 1] < 0xE000) {
      put(0x10000 + ((u - 0xD800) << 10) + (units[i + 1] - 0xDC00));
      ++i;
    } else if (u >= 0xD800 && u < 0xE000) {
      put(0xFFFD);
    } else {
      put(u);
    }
  }
  return out;
}

// A char variable as text: a row (or column) of characters, or empty. What the element type is
// depends on the writer: MATLAB stores UTF-16, matio and scipy may store UTF-8 or 8-bit.
std::optional<std::string> CharText(const matvar_t* v) {
  if (v->class_type != MAT_C_CHAR || v->rank != 2 || (v->dims[0] > 1 && v->dims[1] > 1)) return std::nullopt;
  const size_t n = v->dims[0] * v->dims[1];
  if (n == 0) return std::string();
  if (v->data == nullptr) return std::nullopt;
  switch (v->data_type) {
    case MAT_T_UINT8:
    case MAT_T_INT8:
      if (v->nbytes < n) return std::nullopt;  // a corrupt file: less data than its dimensions
      return std::string(static_cast<const char*>(v->data), n);
    case MAT_T_UTF8: {
      // The dimensions count characters, not bytes, so the text is the buffer (nbytes), which matio
      // may pad with NULs; a NUL is never part of a name.
      std::string text(static_cast<const char*>(v->data), v->nbytes > 0 ? v->nbytes : n);
      text.resize(std::min(text.size(), text.find('\0')));
      return text;
    }
    case MAT_T_UINT16:
    case MAT_T_INT16:
    case MAT_T_UTF16:
      if (v->nbytes / sizeof(std::uint16_t) < n) return std::nullopt;  // less data than its dimensions
      return Utf16ToUtf8(static_cast<const std::uint16_t*>(v->data), n);
    default:
      return std::nullopt;
  }
}

template <typename T>
void Convert(const void* data, size_t n, double* out) {
  const T* p = static_cast<const T*>(data);
  for (size_t i = 0; i < n; ++i) out[i] = static_cast<double>(p[i]);
}

// Reads variables by name from one open file. Numbers may come in any real numeric class (a user's
// int32(75) is as good as 75); logical, complex, sparse, cell, struct and char are not numbers.
class MatReader {
 public:
  explicit MatReader(const std::string& path) : path_(path) {
    mat_ = Mat_Open(path.c_str(), MAT_ACC_RDONLY);
    if (mat_ == nullptr) {
      throw InputError(fmt::format(
          "{}: cannot open as a MAT file (missing, unreadable, or not MATLAB level 5/7.3)", path));
    }
  }
  ~MatReader() { Mat_Close(mat_); }
  MatReader(const MatReader&) = delete;
  MatReader& operator=(const MatReader&) = delete;

  const std::string& path() const { return path_; }
  [[noreturn]] void Fail(const std::string& var, const std::string& why) const {
    rovbench::Fail(path_, var, why);
  }

  bool Has(const char* name) { return Get(name) != nullptr; }

  std::optional<MatX> Numeric(const char* name) {
    const matvar_t* v = Get(name);
    if (v == nullptr) return std::nullopt;
    if (v->class_type == MAT_C_CHAR || v->class_type == MAT_C_CELL || v->class_type == MAT_C_STRUCT ||
        v->class_type == MAT_C_SPARSE || v->class_type == MAT_C_OBJECT || v->class_type == MAT_C_FUNCTION ||
        v->class_type == MAT_C_OPAQUE || v->class_type == MAT_C_EMPTY || v->isLogical) {
      Fail(name, "must be a full real numeric array");
    }
    if (v->isComplex) Fail(name, "must be real, not complex");
    if (v->rank != 2) Fail(name, fmt::format("must be a matrix (2 dimensions), not {}", Dims(v)));
    const auto rows = static_cast<Eigen::Index>(v->dims[0]), cols = static_cast<Eigen::Index>(v->dims[1]);
    MatX m(rows, cols);
    const size_t n = static_cast<size_t>(rows * cols);
    if (n > 0) {
      if (v->data == nullptr) Fail(name, "has no data");
      // matio sizes the buffer by what the file holds, which a corrupt file makes less than the
      // dimensions say (the fuzzer found the read past its end).
      const std::size_t element = Mat_SizeOf(v->data_type);
      if (element == 0 || v->nbytes / element < n)
        Fail(name,
             fmt::format("holds {} bytes of data, less than its {} dimensions need", v->nbytes, Dims(v)));
      double* out = m.data();
      switch (v->data_type) {
        case MAT_T_DOUBLE:
          Convert<double>(v->data, n, out);
          break;
        case MAT_T_SINGLE:
          Convert<float>(v->data, n, out);
          break;
        case MAT_T_INT8:
          Convert<std::int8_t>(v->data, n, out);
          break;
        case MAT_T_UINT8:
          Convert<std::uint8_t>(v->data, n, out);
          break;
        case MAT_T_INT16:
          Convert<std::int16_t>(v->data, n, out);
          break;
        case MAT_T_UINT16:
          Convert<std::uint16_t>(v->data, n, out);
          break;
        case MAT_T_INT32:
          Convert<std::int32_t>(v->data, n, out);
          break;
        case MAT_T_UINT32:
          Convert<std::uint32_t>(v->data, n, out);
          break;
        case MAT_T_INT64:
          Convert<std::int64_t>(v->data, n, out);
          break;
        case MAT_T_UINT64:
          Convert<std::uint64_t>(v->data, n, out);
          break;
        default:
          Fail(name, "must be a full real numeric array");
      }
    }
    if (!m.allFinite()) {
      for (Eigen::Index j = 0; j < cols; ++j) {
        for (Eigen::Index i = 0; i < rows; ++i) {
          if (!std::isfinite(m(i, j))) Fail(name, fmt::format("entry ({},{}) is {}", i + 1, j + 1, m(i, j)));
        }
      }
    }
    return m;
  }

  MatX RequiredNumeric(const char* name, const char* what) {
    std::optional<MatX> m = Numeric(name);
    if (!m) Fail(name, fmt::format("missing: {}", what));
    return *m;
  }

  std::optional<std::string> Text(const char* name) {
    const matvar_t* v = Get(name);
    if (v == nullptr) return std::nullopt;
    std::optional<std::string> s = CharText(v);
    if (!s) Fail(name, fmt::format("must be a char row vector (text), not a {} {}", ClassName(v), Dims(v)));
    return s;
  }

  // A cell array (any shape, read in MATLAB's linear order) of char rows.
  std::optional<std::vector<std::string>> Texts(const char* name) {
    matvar_t* v = Get(name);
    if (v == nullptr) return std::nullopt;
    if (v->class_type != MAT_C_CELL) {
      Fail(name, fmt::format("must be a cell array of char rows (e.g. {{'x'; 'y'}}), not a {} {}",
                             ClassName(v), Dims(v)));
    }
    size_t n = 1;
    for (int i = 0; i < v->rank; ++i) n *= v->dims[i];
    std::vector<std::string> out;
    for (size_t i = 0; i < n; ++i) {
      const matvar_t* e = Mat_VarGetCell(v, static_cast<int>(i));
      std::optional<std::string> s = e == nullptr ? std::nullopt : CharText(e);
      if (!s) Fail(name, fmt::format("element {} is not a char row vector", i + 1));
      out.push_back(*s);
    }
    return out;
  }

 private:
  static std::string ClassName(const matvar_t* v) {
    switch (v->class_type) {
      case MAT_C_CELL:
        return "cell";
      case MAT_C_STRUCT:
        return "struct";
      case MAT_C_CHAR:
        return "char";
      case MAT_C_SPARSE:
        return "sparse";
      case MAT_C_DOUBLE:
        return "double";
      case MAT_C_SINGLE:
        return "single";
      default:
        return "non-text";
    }
  }
  // Mat_VarRead scans the file for the name; variables are cached so each is read once.
  matvar_t* Get(const char* name) {
    auto it = cache_.find(name);
    if (it == cache_.end()) it = cache_.emplace(name, VarPtr(matutil::ReadVariable(mat_, name, path_))).first;
    return it->second.get();
  }

  std::string path_;
  mat_t* mat_ = nullptr;
  std::map<std::string, VarPtr> cache_;
};

double AsScalar(const MatReader& r, const char* name, const MatX& m) {
  if (m.size() != 1) r.Fail(name, fmt::format("must be a scalar (1x1), got {}x{}", m.rows(), m.cols()));
  return m(0, 0);
}

VecX AsVector(const MatReader& r, const char* name, const MatX& m, Eigen::Index n, const char* what) {
  if ((m.rows() != 1 && m.cols() != 1) || m.size() != n) {
    r.Fail(name, fmt::format("must be a vector of {} entries ({}), got {}x{}", n, what, m.rows(), m.cols()));
  }
  return Eigen::Map<const VecX>(m.data(), n);
}

// 6x6, or 6 entries for a diagonal matrix (the book's M_A, D_L and D_Q are diagonal).
Mat6 AsMat6(const MatReader& r, const char* name, const MatX& m) {
  if (m.rows() == 6 && m.cols() == 6) return m;
  if ((m.rows() == 1 || m.cols() == 1) && m.size() == 6) return Eigen::Map<const Vec6>(m.data()).asDiagonal();
  r.Fail(name, fmt::format("must be 6x6 (or 6 entries for a diagonal), got {}x{}", m.rows(), m.cols()));
}

bool Agree(double a, double b, double scale) {
  return std::abs(a - b) <= kAgreementTol * std::max({std::abs(a), std::abs(b), scale});
}

// -x with a zero kept +0: M_A and Ma = -M_A both print without "-0", and every other double
// negates exactly, so a vehicle reads back bit for bit.
Mat6 Negated(const Mat6& m) {
  return m.unaryExpr([](double x) { return x == 0.0 ? 0.0 : -x; });
}

// ValidateVehicle names the YAML keys; a MAT file's reader wants its own variables.
constexpr std::array<std::pair<const char*, const char*>, 14> kYamlToMat = {{
    {"mass_kg", "m"},
    {"gravity_m_s2", "g"},
    {"weight_N", "W"},
    {"buoyancy_N", "B"},
    {"inertia_kg_m2", "I"},
    {"center_of_gravity_m", "rg"},
    {"center_of_buoyancy_m", "rb"},
    {"added_mass_si", "Ma"},
    {"linear_damping_si", "DL"},
    {"quadratic_damping_si", "DQ"},
    {"thrusters.gain_N_per_V", "fT"},
    {"thrusters.command_min_V", "umin"},
    {"thrusters.command_max_V", "umax"},
    {"thrusters.configuration_matrix", "T"},
}};

void ValidateAsMat(const Vehicle& v, const std::string& path) {
  try {
    ValidateVehicle(v, path);
  } catch (const InputError& e) {
    const std::string msg = e.what();
    for (const auto& [yaml, mat] : kYamlToMat) {
      const std::string prefix = fmt::format("{}: {}: ", path, yaml);
      if (msg.rfind(prefix, 0) == 0) {
        std::string why = msg.substr(prefix.size());
        // The added-mass message speaks of M_A; say how it relates to the variable.
        if (std::string(mat) == "Ma") why += " (M_A = -Ma)";
        Fail(path, mat, why);
      }
    }
    throw;
  }
}

}  // namespace

bool HasMatExtension(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  return ext == ".mat";
}

// ---- Linear models ------------------------------------------------------------------------------

void WriteStateSpaceMat(const StateSpace& ss, const std::string& path) {
  ValidateStateSpace(ss, path);
  WriteMatFile(path, [&](MatWriter& w) {
    w.Matrix("A", ss.A);
    w.Matrix("B", ss.B);
    w.Matrix("C", ss.C);
    w.Matrix("D", ss.D);
    w.Scalar("Ts", ss.sample_time_s);
    w.Strings("StateName", ss.states);
    w.Strings("InputName", ss.inputs);
    w.Strings("OutputName", ss.outputs);
  });
}

StateSpace ReadStateSpaceMat(const std::string& path) {
  MatReader r(path);
  StateSpace ss;
  ss.A = r.RequiredNumeric("A", "the state matrix A (n x n)");
  ss.B = r.RequiredNumeric("B", "the input matrix B (n x m)");
  ss.C = r.RequiredNumeric("C", "the output matrix C (p x n)");
  ss.D = r.RequiredNumeric("D", "the feedthrough matrix D (p x m)");
  if (std::optional<MatX> ts = r.Numeric("Ts")) {
    ss.sample_time_s = AsScalar(r, "Ts", *ts);
    if (ss.sample_time_s < 0.0) {
      r.Fail("Ts", fmt::format("{} is negative (MATLAB's -1, an unspecified sample time, is not supported: "
                               "give the period in s, or 0 for continuous time)",
                               ss.sample_time_s));
    }
  }
  // Names: given, or generated in MATLAB's style when absent.
  auto names = [&](const char* var, Eigen::Index count, const char* what, const char* prefix) {
    std::optional<std::vector<std::string>> given = r.Texts(var);
    if (!given) {
      std::vector<std::string> generated;
      for (Eigen::Index i = 0; i < count; ++i) generated.push_back(fmt::format("{}{}", prefix, i + 1));
      return generated;
    }
    if (static_cast<Eigen::Index>(given->size()) != count) {
      r.Fail(var, fmt::format("{} names for {} {}", given->size(), count, what));
    }
    return *given;
  };
  ss.states = names("StateName", ss.A.rows(), "states (rows of A)", "x");
  ss.inputs = names("InputName", ss.B.cols(), "inputs (columns of B)", "u");
  ss.outputs = names("OutputName", ss.C.rows(), "outputs (rows of C)", "y");
  ValidateStateSpace(ss, path);
  return ss;
}

// ---- Vehicles -----------------------------------------------------------------------------------

void WriteVehicleMat(const Vehicle& v, const std::string& path) {
  ValidateVehicle(v, path);
  WriteMatFile(path, [&](MatWriter& w) {
    w.String("name", v.name);
    w.Scalar("m", v.mass_kg);
    w.Scalar("g", v.gravity_m_s2);
    w.Scalar("W", v.weight_N);
    w.Scalar("B", v.buoyancy_N);
    w.Matrix("rg", v.r_g_m);
    w.Matrix("rb", v.r_b_m);
    w.Scalar("zb", v.r_b_m(2));
    w.Matrix("I", v.inertia_kg_m2);
    w.Scalar("Ix", v.inertia_kg_m2(0, 0));
    w.Scalar("Iy", v.inertia_kg_m2(1, 1));
    w.Scalar("Iz", v.inertia_kg_m2(2, 2));
    w.Matrix("M", RigidBodyMass(v));
    w.Matrix("Ma", Negated(v.added_mass));
    w.Matrix("DL", v.linear_damping);
    w.Matrix("DQ", v.quadratic_damping);
    w.Matrix("T", v.thruster_matrix);
    w.Scalar("fT", v.thruster_gain);
    w.Matrix("umin", v.command_min_V);
    w.Matrix("umax", v.command_max_V);
  });
}

Vehicle ReadVehicleMat(const std::string& path) {
  MatReader r(path);
  Vehicle v;

  if (std::optional<std::string> name = r.Text("name")) {
    v.name = *name;
  } else {
    v.name = std::filesystem::path(path).stem().string();
  }

  std::optional<Mat6> M;
  if (std::optional<MatX> m = r.Numeric("M")) {
    if (m->rows() != 6 || m->cols() != 6) {
      r.Fail("M",
             fmt::format("must be the 6x6 rigid-body mass matrix M_RB, got {}x{}", m->rows(), m->cols()));
    }
    M = *m;
  }

  // Mass: the scripts read m(1) (Sect. 4.1: m(1) - Zwdot), so a vector m is read the same way.
  if (std::optional<MatX> m = r.Numeric("m")) {
    if (m->size() == 0) r.Fail("m", "is empty");
    v.mass_kg = (*m)(0, 0);
  } else if (M) {
    v.mass_kg = (*M)(0, 0);
  } else {
    r.Fail("m", "missing: give the mass m [kg], or the rigid-body mass matrix M");
  }

  // Inertia about the body origin.
  std::optional<MatX> I = r.Numeric("I");
  if (I && (I->rows() != 3 || I->cols() != 3)) {
    r.Fail("I", fmt::format("must be the 3x3 inertia tensor, got {}x{}", I->rows(), I->cols()));
  }
  const std::array<const char*, 3> diag_names = {"Ix", "Iy", "Iz"};
  std::array<std::optional<double>, 3> diag;
  int diag_given = 0;
  for (int i = 0; i < 3; ++i) {
    if (std::optional<MatX> x = r.Numeric(diag_names[i])) {
      diag[i] = AsScalar(r, diag_names[i], *x);
      ++diag_given;
    }
  }
  if (diag_given > 0 && diag_given < 3) {
    for (int i = 0; i < 3; ++i) {
      if (!diag[i]) {
        r.Fail(diag_names[i], "missing: Ix, Iy and Iz go together (or give the 3x3 inertia tensor I)");
      }
    }
  }
  if (I) {
    v.inertia_kg_m2 = *I;
  } else if (diag_given == 3) {
    v.inertia_kg_m2 = Vec3(*diag[0], *diag[1], *diag[2]).asDiagonal();
  } else if (M) {
    v.inertia_kg_m2 = M->bottomRightCorner<3, 3>();
  } else {
    r.Fail("I",
           "missing: give the inertia tensor I (3x3), or Ix, Iy and Iz [kg m^2], or the rigid-body mass "
           "matrix M");
  }
  if (diag_given == 3) {
    const double scale = v.inertia_kg_m2.cwiseAbs().maxCoeff();
    for (int i = 0; i < 3; ++i) {
      if (!Agree(*diag[i], v.inertia_kg_m2(i, i), scale)) {
        r.Fail(diag_names[i], fmt::format("{} disagrees with the inertia's diagonal entry {} (from {}); give "
                                          "one of them, or make them equal",
                                          *diag[i], v.inertia_kg_m2(i, i),
                                          I ? fmt::format("I({},{})", i + 1, i + 1)
                                            : fmt::format("M({},{})", i + 4, i + 4)));
      }
    }
  }

  // Centre of gravity: rg, else from M's coupling block m S(r_G) (Eq. 2.3), else the origin.
  if (std::optional<MatX> rg = r.Numeric("rg")) {
    v.r_g_m = AsVector(r, "rg", *rg, 3, "x_G, y_G, z_G [m]");
  } else if (M && v.mass_kg != 0.0) {
    // M_RB's -m S(r_G) block holds -0 entries; a printed vehicle should not show "-0".
    const Vec3 from_m = Vec3((*M)(5, 1), (*M)(3, 2), (*M)(4, 0)) / v.mass_kg;
    v.r_g_m = from_m.unaryExpr([](double x) { return x == 0.0 ? 0.0 : x; });
  }

  // M, when given, must be the M_RB that m, rg and I make (Eq. 1.3): it is the scripts' copy of them.
  if (M) {
    const Mat6 expected = RigidBodyMass(v);
    const double scale = expected.cwiseAbs().maxCoeff();
    for (int j = 0; j < 6; ++j) {
      for (int i = 0; i < 6; ++i) {
        if (!Agree((*M)(i, j), expected(i, j), scale)) {
          r.Fail("M", fmt::format(
                          "entry ({},{}) = {} disagrees with {} from m, rg and I (M must be the rigid-body "
                          "mass matrix of Eq. 1.3, [m*eye(3), -m*S(rg); m*S(rg), I]); edit them together",
                          i + 1, j + 1, (*M)(i, j), expected(i, j)));
        }
      }
    }
  }

  // Centre of buoyancy: rb, or xb, yb, zb (the scripts use zb alone: -zb*W).
  std::optional<MatX> zb = r.Numeric("zb");
  if (std::optional<MatX> rb = r.Numeric("rb")) {
    v.r_b_m = AsVector(r, "rb", *rb, 3, "x_B, y_B, z_B [m]");
    if (zb && !Agree(AsScalar(r, "zb", *zb), v.r_b_m(2), 0.0)) {
      r.Fail("zb", fmt::format("{} disagrees with rb(3) = {}; give one of them, or make them equal",
                               AsScalar(r, "zb", *zb), v.r_b_m(2)));
    }
  } else if (zb) {
    v.r_b_m(2) = AsScalar(r, "zb", *zb);
    if (std::optional<MatX> xb = r.Numeric("xb")) v.r_b_m(0) = AsScalar(r, "xb", *xb);
    if (std::optional<MatX> yb = r.Numeric("yb")) v.r_b_m(1) = AsScalar(r, "yb", *yb);
  } else {
    r.Fail("zb",
           "missing: give the centre of buoyancy, rb (3x1) or zb [m] (z down: negative above the origin)");
  }

  v.weight_N = AsScalar(r, "W", r.RequiredNumeric("W", "the weight W [N]"));
  v.buoyancy_N = AsScalar(r, "B", r.RequiredNumeric("B", "the buoyancy B [N]"));
  if (std::optional<MatX> g = r.Numeric("g")) v.gravity_m_s2 = AsScalar(r, "g", *g);

  const Mat6 Ma = AsMat6(
      r, "Ma", r.RequiredNumeric("Ma", "the added-mass derivatives Ma = -M_A (6x6) [kg, kg m, kg m^2]"));
  for (int i = 0; i < 6; ++i) {
    if (Ma(i, i) > 0.0) {
      r.Fail("Ma", fmt::format("diagonal entry ({},{}) = {} is positive: Ma holds the derivatives X_udot, "
                               "Y_vdot, ... with their sign (negative), Ma = -M_A, as the book's scripts use "
                               "it (ML = M - Ma, Xudot = Ma(1,1)); store -M_A",
                               i + 1, i + 1, Ma(i, i)));
    }
  }
  v.added_mass = Negated(Ma);
  v.linear_damping =
      AsMat6(r, "DL", r.RequiredNumeric("DL", "the linear damping D_L (6x6, positive) [N s/m, N m s/rad]"));
  v.quadratic_damping =
      AsMat6(r, "DQ",
             r.RequiredNumeric("DQ", "the quadratic damping D_Q (6x6, positive) [N s^2/m^2, N m s^2/rad^2]"));

  const MatX T = r.RequiredNumeric("T", "the thruster configuration matrix T (6 x n)");
  if (T.rows() != 6 || T.cols() < 1) {
    r.Fail("T", fmt::format("must be 6 x n (one column per thruster), got {}x{}{}", T.rows(), T.cols(),
                            T.cols() == 6 ? " (transposed?)" : ""));
  }
  v.thruster_matrix = T;
  const Eigen::Index n = T.cols();
  if (std::optional<MatX> f = r.Numeric("fT")) v.thruster_gain = AsScalar(r, "fT", *f);
  auto limits = [&](const char* name, double fallback) -> VecX {
    std::optional<MatX> u = r.Numeric(name);
    if (!u) return VecX::Constant(n, fallback);
    if (u->size() == 1) return VecX::Constant(n, (*u)(0, 0));
    return AsVector(r, name, *u, n, "one command limit [V] per thruster, or one for all");
  };
  v.command_min_V = limits("umin", -100.0);
  v.command_max_V = limits("umax", 100.0);

  ValidateAsMat(v, path);
  return v;
}

}  // namespace rovbench
