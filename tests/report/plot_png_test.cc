// What the PNG figures show, read back from the files: the page size in the IHDR chunk, and the
// pixels, decoded here (zlib's inflate and the PNG row filters): the data drawn in the colours each
// plot promises (report/plot.h, report/identification_plots.h), over a white page.
#include "rovbench/report/plot.h"

#include <gtest/gtest.h>
#include <zlib.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <iterator>
#include <set>
#include <string>
#include <vector>

#include "rovbench/report/analysis_plots.h"
#include "rovbench/report/identification_plots.h"
#include "test_util.h"

namespace rovbench {
namespace {

struct Image {
  int width = 0, height = 0;
  std::vector<std::uint8_t> rgb;  // 3 bytes a pixel, row by row
  bool ok = false;
};

std::string ReadBytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

// Width and height from the IHDR chunk, which the PNG specification puts first, right after the
// 8-byte signature: length (4), "IHDR" (4), width (4, big-endian), height (4).
std::pair<long, long> IhdrSize(const std::string& bytes) {
  if (bytes.size() < 24 || bytes.compare(0, 8, std::string("\x89PNG\r\n\x1a\n", 8)) != 0 ||
      bytes.compare(12, 4, "IHDR") != 0) {
    return {-1, -1};
  }
  auto be32 = [&](std::size_t at) {
    long v = 0;
    for (std::size_t i = 0; i < 4; ++i) v = (v << 8) | static_cast<unsigned char>(bytes[at + i]);
    return v;
  };
  return {be32(16), be32(20)};
}

// Decodes an 8-bit RGB or RGBA, non-interlaced PNG (what cairo writes) by the specification: the
// IDAT chunks concatenated are one zlib stream of rows, each prefixed by its filter type (0 none,
// 1 sub, 2 up, 3 average, 4 Paeth), undone here. Any other kind of PNG is reported as not decoded.
Image Decode(const std::string& path) {
  Image out;
  const std::string bytes = ReadBytes(path);
  const auto [w, h] = IhdrSize(bytes);
  if (w <= 0 || h <= 0 || bytes.size() < 33) return out;
  const int depth = static_cast<unsigned char>(bytes[24]), colour = static_cast<unsigned char>(bytes[25]);
  const int interlace = static_cast<unsigned char>(bytes[28]);
  if (depth != 8 || (colour != 2 && colour != 6) || interlace != 0) return out;
  const std::size_t channels = colour == 6 ? 4 : 3;
  std::string idat;
  for (std::size_t at = 8; at + 12 <= bytes.size();) {
    std::size_t length = 0;
    for (std::size_t i = 0; i < 4; ++i) length = (length << 8) | static_cast<unsigned char>(bytes[at + i]);
    const std::string type = bytes.substr(at + 4, 4);
    if (at + 12 + length > bytes.size()) return out;
    if (type == "IDAT") idat += bytes.substr(at + 8, length);
    if (type == "IEND") break;
    at += 12 + length;
  }
  const std::size_t width = static_cast<std::size_t>(w), height = static_cast<std::size_t>(h);
  const std::size_t stride = width * channels;
  std::vector<unsigned char> raw(height * (stride + 1));
  uLongf raw_size = static_cast<uLongf>(raw.size());
  if (uncompress(raw.data(), &raw_size, reinterpret_cast<const Bytef*>(idat.data()),
                 static_cast<uLong>(idat.size())) != Z_OK ||
      raw_size != raw.size()) {
    return out;
  }
  std::vector<unsigned char> px(height * stride);
  for (std::size_t y = 0; y < height; ++y) {
    const unsigned char filter = raw[y * (stride + 1)];
    const unsigned char* in = &raw[y * (stride + 1) + 1];
    unsigned char* row = &px[y * stride];
    const unsigned char* up = y > 0 ? &px[(y - 1) * stride] : nullptr;
    for (std::size_t i = 0; i < stride; ++i) {
      const int a = i >= channels ? row[i - channels] : 0;
      const int b = up ? up[i] : 0;
      const int c = up && i >= channels ? up[i - channels] : 0;
      int predictor = 0;
      switch (filter) {
        case 0:
          break;
        case 1:
          predictor = a;
          break;
        case 2:
          predictor = b;
          break;
        case 3:
          predictor = (a + b) / 2;
          break;
        case 4: {
          const int p = a + b - c, pa = std::abs(p - a), pb = std::abs(p - b), pc = std::abs(p - c);
          predictor = pa <= pb && pa <= pc ? a : (pb <= pc ? b : c);
          break;
        }
        default:
          return out;
      }
      row[i] = static_cast<unsigned char>((in[i] + predictor) & 0xff);
    }
  }
  // RGBA on the white page: composite over white (cairo's background is opaque anyway).
  out.rgb.resize(width * height * 3);
  for (std::size_t i = 0; i < width * height; ++i) {
    const unsigned char* p = &px[i * channels];
    const int alpha = channels == 4 ? p[3] : 255;
    for (std::size_t k = 0; k < 3; ++k)
      out.rgb[3 * i + k] = static_cast<std::uint8_t>((p[k] * alpha + 255 * (255 - alpha) + 127) / 255);
  }
  out.width = static_cast<int>(w);
  out.height = static_cast<int>(h);
  out.ok = true;
  return out;
}

// Pixels by hue, tolerant of antialiasing (a line's edge pixels are its colour blended with the
// white page): the page, the ink and the grid are grey (r = g = b), the data colours are not.
enum class Hue { Grey, Blue, Red, Green, Other };
Hue HueOf(int r, int g, int b) {
  if (b > r + 60 && b > g + 40) return Hue::Blue;   // (0, 90, 200) and its blends
  if (r > b + 60 && r > g + 60) return Hue::Red;    // (220, 60, 30)
  if (g > r + 60 && g > b + 40) return Hue::Green;  // (0, 150, 70)
  if (std::abs(r - g) < 8 && std::abs(g - b) < 8) return Hue::Grey;
  return Hue::Other;
}

struct Census {
  long white = 0, blue = 0, red = 0, green = 0, coloured = 0;  // coloured: not grey
  long blue_columns = 0;                                       // image columns holding a blue pixel
  std::size_t colours = 0;
};

Census Count(const Image& im) {
  Census c;
  std::set<std::uint32_t> colours;
  std::vector<char> blue_column(static_cast<std::size_t>(im.width), 0);
  for (int y = 0; y < im.height; ++y) {
    for (int x = 0; x < im.width; ++x) {
      const std::size_t i = 3 * (static_cast<std::size_t>(y) * static_cast<std::size_t>(im.width) +
                                 static_cast<std::size_t>(x));
      const int r = im.rgb[i], g = im.rgb[i + 1], b = im.rgb[i + 2];
      colours.insert(static_cast<std::uint32_t>(r << 16 | g << 8 | b));
      if (r == 255 && g == 255 && b == 255) ++c.white;
      const Hue hue = HueOf(r, g, b);
      c.coloured += hue != Hue::Grey ? 1 : 0;
      switch (hue) {
        case Hue::Blue:
          ++c.blue;
          blue_column[static_cast<std::size_t>(x)] = 1;
          break;
        case Hue::Red:
          ++c.red;
          break;
        case Hue::Green:
          ++c.green;
          break;
        default:
          break;
      }
    }
  }
  for (const char b : blue_column) c.blue_columns += b;
  c.colours = colours.size();
  return c;
}

SimulationResult OpenLoopRun(double scale) {
  SimulationResult r;
  const int n = 300;
  r.t = VecX::LinSpaced(n, 0.0, 30.0);
  r.states.resize(12, n);
  r.commands = MatX::Zero(6, n);
  for (int k = 0; k < n; ++k) {
    for (int i = 0; i < 12; ++i) r.states(i, k) = scale * std::sin(0.2 * (i + 1) * r.t(k) + i);
  }
  return r;
}

// One decoded figure with its size checked both ways.
Census Expect(const std::string& path, int width, int height) {
  const std::string bytes = ReadBytes(path);
  const auto [w, h] = IhdrSize(bytes);
  EXPECT_EQ(w, width) << path;
  EXPECT_EQ(h, height) << path;
  const Image im = Decode(path);
  EXPECT_TRUE(im.ok) << path << ": not an 8-bit RGB(A) PNG, or a corrupt one";
  if (!im.ok) return {};
  const Census c = Count(im);
  // A page: mostly white background, and not one colour (the axes, text and data are drawn).
  EXPECT_GT(c.white, static_cast<long>(width) * height / 2) << path;
  EXPECT_GT(c.colours, 20u) << path;
  return c;
}

TEST(PlotPng, OpenLoopPanelsShowTheRunInBlueAndAnOverlayInRed) {
  test::TempDir dir;
  PlotOpenLoop(OpenLoopRun(1.0), dir.Path("run.png"), "open loop");
  // report/plot.cc: a 1500 x 1300 px page.
  const Census plain = Expect(dir.Path("run.png"), 1500, 1300);
  // Twelve panels of curves over the whole time axis: blue lines across most of the page's width
  // (three columns of panels), tens of thousands of pixels (61534 measured, so a third of that
  // asserted); no second colour without an overlay.
  EXPECT_GT(plain.blue, 20000);
  EXPECT_GT(plain.blue_columns, 1500 / 2);
  EXPECT_EQ(plain.red, 0);
  // The same run with an overlay: its dashed curves add the second colour.
  PlotWithOverlay(OpenLoopRun(1.0), OpenLoopRun(0.5).states, "run", "half", dir.Path("overlay.png"),
                  "overlay");
  const Census overlay = Expect(dir.Path("overlay.png"), 1500, 1300);
  EXPECT_GT(overlay.red, 8000);  // 23880 measured
  EXPECT_GT(overlay.blue, 20000);
  // Different data draws a different figure.
  PlotOpenLoop(OpenLoopRun(0.3), dir.Path("other.png"), "open loop");
  EXPECT_NE(Decode(dir.Path("other.png")).rgb, Decode(dir.Path("run.png")).rgb);
}

ClosedLoopResult Loop(double scale) {
  ClosedLoopResult r;
  const int n = 400;
  r.t = VecX::LinSpaced(n, 0.0, 40.0);
  r.states.resize(12, n);
  r.commands.resize(6, n);
  r.reference = MatX::Zero(6, n);
  r.tau_demand = MatX::Zero(6, n);
  r.tau_unmet = MatX::Zero(6, n);
  for (int k = 0; k < n; ++k) {
    const double t = r.t(k);
    for (int i = 0; i < 12; ++i)
      r.states(i, k) = scale * (1.0 - std::exp(-0.1 * (i + 1) * t)) * std::cos(0.3 * t + i);
    for (int j = 0; j < 6; ++j) r.commands(j, k) = scale * 50.0 * std::sin(0.2 * t + j);
    r.reference(0, k) = 2.0;
    r.reference(1, k) = 2.0;
  }
  return r;
}

TEST(PlotPng, AComparisonDrawsEachRunInItsOwnColour) {
  test::TempDir dir;
  const ClosedLoopResult a = Loop(1.0), b = Loop(0.6), c = Loop(0.3);
  PlotComparison({{"first", &a}}, dir.Path("one.png"), "one run");
  const Census one = Expect(dir.Path("one.png"), 1500, 1300);
  // The first run's colour is (0, 90, 200), the second's (220, 60, 30), the third's (0, 150, 70).
  EXPECT_GT(one.blue, 8000);  // 26251 measured; a third of each measured count is asserted
  EXPECT_EQ(one.red, 0);
  EXPECT_EQ(one.green, 0);
  PlotComparison({{"first", &a}, {"second", &b}, {"third", &c}}, dir.Path("three.png"), "three runs");
  const Census three = Expect(dir.Path("three.png"), 1500, 1300);
  EXPECT_GT(three.blue, 6000);   // 18556
  EXPECT_GT(three.red, 4500);    // 13742
  EXPECT_GT(three.green, 3400);  // 10304
}

TEST(PlotPng, AnIdentificationFitShowsMeasuredAndModel) {
  test::TempDir dir;
  FitPlot p;
  p.title = "fit";
  p.x_label = "t [s]";
  p.y_label = "r [rad/s]";
  p.x = VecX::LinSpaced(200, 0.0, 20.0);
  p.predicted = (0.3 * p.x.array()).sin();
  p.measured = p.predicted + 0.05 * (2.1 * p.x.array()).cos().matrix();
  PlotIdentificationFit(p, dir.Path("fit.png"));
  // report/identification_plots.cc: a 1400 x 1000 px page; measured blue, the model red.
  const Census c = Expect(dir.Path("fit.png"), 1400, 1000);
  EXPECT_GT(c.blue, 2500);  // 7820 measured; a third asserted
  EXPECT_GT(c.red, 1200);   // 3716
}

TEST(PlotPng, SingularValuesAreDrawnOnTheirPage) {
  test::TempDir dir;
  SigmaResult s;
  s.w_rad_s = VecX::LinSpaced(100, -2.0, 1.0).unaryExpr([](double e) { return std::pow(10.0, e); });
  s.singular_values.resize(3, 100);
  for (int k = 0; k < 100; ++k) {
    for (int i = 0; i < 3; ++i) s.singular_values(i, k) = (3.0 - i) / (1.0 + (i + 1) * s.w_rad_s(k));
  }
  s.condition_number = s.singular_values.row(0).cwiseQuotient(s.singular_values.row(2)).transpose();
  PlotSingularValues(s, dir.Path("sigma.png"), "sigma");
  // report/analysis_plots.cc: a 1500 x 1250 px page; the curves are the only colour on it.
  const Census c = Expect(dir.Path("sigma.png"), 1500, 1250);
  EXPECT_GT(c.coloured, 4800);  // 14506 measured; a third asserted
  s.singular_values *= 10.0;
  PlotSingularValues(s, dir.Path("sigma10.png"), "sigma");
  EXPECT_NE(Decode(dir.Path("sigma10.png")).rgb, Decode(dir.Path("sigma.png")).rgb);
}

}  // namespace
}  // namespace rovbench
