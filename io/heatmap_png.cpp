// The PNG heat map of a GridRaster (io/raster_io.hpp): the map, the title, the legend column
// (north arrow, unit, colour bar with ticks, nodata swatch) and the scale bar, drawn with OpenCV.
#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <string>
#include <utility>
#include <vector>

#include "core/atomic_file.hpp"
#include "core/error.hpp"
#include "io/raster_check.hpp"
#include "io/raster_io.hpp"

namespace fieldslam::io {

namespace {

/// Hershey fonts have ASCII only: spell out common symbols ("²" -> "^2", drawn as a superscript
/// by Font), replace other non-ASCII characters by '?'.
std::string ToAscii(const std::string& s) {
  static const std::pair<const char*, const char*> kSymbols[] = {
      {"\xC2\xB2", "^2"},    {"\xC2\xB3", "^3"},    {"\xC2\xB0", "deg"},
      {"\xC2\xB5", "u"},     {"\xCE\xBC", "u"},     {"\xC2\xB7", "*"},
      {"\xE2\x88\x92", "-"}, {"\xE2\x80\x93", "-"}, {"\xE2\x86\x91", "^"}};
  std::string out;
  for (std::size_t i = 0; i < s.size();) {
    const unsigned char c = static_cast<unsigned char>(s[i]);
    if (c < 0x80) {
      out += s[i++];
      continue;
    }
    bool matched = false;
    for (const auto& [utf8, ascii] : kSymbols) {
      const std::string key(utf8);
      if (s.compare(i, key.size(), key) == 0) {
        out += ascii;
        i += key.size();
        matched = true;
        break;
      }
    }
    if (matched) continue;
    // Skip one UTF-8 sequence (lead byte and its continuation bytes).
    ++i;
    while (i < s.size() && (static_cast<unsigned char>(s[i]) & 0xC0) == 0x80) ++i;
    out += '?';
  }
  return out;
}

/// A piece of a label: normal text or a superscript exponent ("^2", "^-1" in the label).
struct TextRun {
  std::string text;
  bool superscript = false;
};

std::vector<TextRun> SplitExponents(const std::string& s) {
  std::vector<TextRun> runs(1);
  for (std::size_t i = 0; i < s.size(); ++i) {
    std::size_t j = i + 1;
    if (s[i] == '^' && j < s.size() && s[j] == '-') ++j;
    const std::size_t digits = j;
    while (j < s.size() && std::isdigit(static_cast<unsigned char>(s[j]))) ++j;
    if (s[i] == '^' && j > digits) {
      runs.push_back({s.substr(i + 1, j - i - 1), true});
      runs.push_back({});
      i = j - 1;
    } else {
      runs.back().text += s[i];
    }
  }
  return runs;
}

/// Tick label with as many decimals as the range needs to tell 4 intervals apart.
std::string FormatTick(double v, double range) {
  int decimals = 0;
  if (range > 0.0) decimals = std::clamp(2 - static_cast<int>(std::floor(std::log10(range))), 0, 6);
  if (std::abs(v) < 0.5 * std::pow(10.0, -decimals)) v = 0.0;  // no "-0.00"
  char buf[64];
  if (std::abs(v) >= 1e7) {
    std::snprintf(buf, sizeof(buf), "%.3g", v);
  } else {
    std::snprintf(buf, sizeof(buf), "%.*f", decimals, v);
  }
  return buf;
}

/// The largest 1, 2 or 5 x 10^k metres not longer than `max_m`.
double NiceLength(double max_m) {
  const double p = std::pow(10.0, std::floor(std::log10(max_m)));
  for (double f : {5.0, 2.0, 1.0}) {
    if (f * p <= max_m) return f * p;
  }
  return p;
}

std::string FormatMetres(double m) {
  char buf[32];
  if (m >= 1000.0) {
    std::snprintf(buf, sizeof(buf), "%g km", m / 1000.0);
  } else {
    std::snprintf(buf, sizeof(buf), "%g m", m);
  }
  return buf;
}

/// Text drawn with one font face, scale and thickness; "^2" and "^-1" become superscripts.
struct Font {
  double scale = 0.5;
  int thickness = 1;
  static constexpr int kFace = cv::FONT_HERSHEY_SIMPLEX;
  static constexpr double kSuperscript = 0.65;  // superscript size relative to the text

  /// Size of `text` (height: above the baseline, without superscripts), and the baseline depth.
  cv::Size Measure(const std::string& text, int* baseline = nullptr) const {
    cv::Size size(0, 0);
    int base = 0;
    for (const TextRun& run : SplitExponents(text)) {
      if (run.text.empty()) continue;
      int b = 0;
      const cv::Size s = cv::getTextSize(run.text, kFace, Scale(run), thickness, &b);
      size.width += s.width;
      if (!run.superscript) {
        size.height = std::max(size.height, s.height);
        base = std::max(base, b);
      }
    }
    if (size.height == 0) size.height = cv::getTextSize("0", kFace, scale, thickness, &base).height;
    if (baseline != nullptr) *baseline = base;
    return size;
  }
  /// Draws `text` with its baseline's left end at `org`.
  void Draw(cv::Mat& img, const std::string& text, cv::Point org,
            const cv::Scalar& colour = cv::Scalar(30, 30, 30)) const {
    const int raise =
        static_cast<int>(0.5 * cv::getTextSize("0", kFace, scale, thickness, nullptr).height);
    for (const TextRun& run : SplitExponents(text)) {
      if (run.text.empty()) continue;
      const cv::Point at(org.x, run.superscript ? org.y - raise : org.y);
      cv::putText(img, run.text, at, kFace, Scale(run), colour, thickness, cv::LINE_AA);
      org.x += cv::getTextSize(run.text, kFace, Scale(run), thickness, nullptr).width;
    }
  }

 private:
  double Scale(const TextRun& run) const { return run.superscript ? kSuperscript * scale : scale; }
};

int Round(double v) { return static_cast<int>(std::lround(v)); }

int AutoPixelsPerCell(const GridRaster& r) {
  int ppc = std::max(1, (600 + r.cols - 1) / r.cols);
  // A tall, narrow grid: keep the height within ~2400 px where the cells allow it.
  if (static_cast<long long>(ppc) * r.rows > 2400) ppc = std::max(1, 2400 / r.rows);
  return ppc;
}

bool IsNodata(float v, float nodata) { return std::isnan(v) || v == nodata; }

const cv::Vec3b kNodataColour(215, 215, 215);
const cv::Scalar kFrame(90, 90, 90);
const cv::Scalar kBlack(0, 0, 0);
constexpr char kNodataLabel[] = "no data";

[[noreturn]] void BadStyle(const std::string& path, const std::string& what) {
  ThrowForFile(core::ErrorKind::kInvalidArgument, path, "bad heat map style: " + what);
}

void CheckStyle(const std::string& path, const HeatmapStyle& style) {
  if ((style.min && !std::isfinite(*style.min)) || (style.max && !std::isfinite(*style.max))) {
    BadStyle(path, "min and max must be finite");
  }
  if (style.min && style.max && *style.min > *style.max) BadStyle(path, "min > max");
  if (style.pixels_per_cell < 0) BadStyle(path, "pixels_per_cell < 0");
}

/// The values the colour bar spans, and whether the grid has empty cells.
struct ColourRange {
  double lo = 0.0;
  double hi = 1.0;
  bool any_nodata = false;
};

/// The style's range, else the data's (else [0, 1] for a grid without data).
ColourRange RangeOf(const GridRaster& raster, const HeatmapStyle& style) {
  double data_lo = INFINITY, data_hi = -INFINITY;
  ColourRange range;
  for (float v : raster.values) {
    if (IsNodata(v, raster.nodata) || !std::isfinite(v)) {
      range.any_nodata = range.any_nodata || IsNodata(v, raster.nodata);
      continue;
    }
    data_lo = std::min(data_lo, static_cast<double>(v));
    data_hi = std::max(data_hi, static_cast<double>(v));
  }
  if (data_lo > data_hi) data_lo = 0.0, data_hi = 1.0;
  const double lo = style.min.value_or(style.max ? std::min(data_lo, *style.max) : data_lo);
  double hi = style.max.value_or(std::max(data_hi, lo));
  if (!(hi > lo)) hi = lo + (lo == 0.0 ? 1.0 : std::abs(lo) * 0.01);  // a constant grid
  range.lo = lo;
  range.hi = hi;
  return range;
}

/// The viridis colour map over [lo, hi]; values outside are clipped.
class ColourMap {
 public:
  ColourMap(double lo, double hi) : lo_(lo), hi_(hi) {
    // Lookup table: row i is the colour of fraction i / 255.
    cv::Mat ramp(256, 1, CV_8UC1);
    for (int i = 0; i < 256; ++i) ramp.at<std::uint8_t>(i) = static_cast<std::uint8_t>(i);
    cv::applyColorMap(ramp, lut_, cv::COLORMAP_VIRIDIS);
  }
  /// Colour of the value `v`.
  cv::Vec3b OfValue(double v) const {
    return OfFraction(std::clamp((v - lo_) / (hi_ - lo_), 0.0, 1.0));
  }
  /// Colour of the fraction `f` in [0, 1] of the range (0: lo, 1: hi).
  cv::Vec3b OfFraction(double f) const { return lut_.at<cv::Vec3b>(Round(f * 255.0)); }

 private:
  double lo_;
  double hi_;
  cv::Mat lut_;
};

/// Where the parts of the image go (px, x right, y down) and the fonts they are drawn with.
struct Layout {
  double s = 1.0;         ///< Size factor of text and lines: grows with the map.
  int u = 0;              ///< Layout unit.
  int margin = 0;         ///< Blank border around everything.
  int map_x = 0;          ///< The map's left edge.
  int map_y = 0;          ///< The map's top edge.
  int map_w = 0;          ///< The map's width: cols * pixels per cell.
  int map_h = 0;          ///< The map's height: rows * pixels per cell.
  double px_per_m = 0.0;  ///< Map pixels per metre.
  Font text;              ///< Legend and scale bar text.
  Font title_font;        ///< Shrunk until the title fits the image width.
  std::string title;      ///< The style's title in ASCII (ToAscii).
  cv::Size title_size;
  std::string unit;  ///< The style's unit in ASCII.
  int text_h = 0;    ///< Height of a digit in `text`.
  // The legend column right of the map, top to bottom: north arrow, unit, colour bar with tick
  // labels, nodata swatch.
  int column_x = 0;
  int bar_w = 0;
  int tick_len = 0;
  std::array<std::string, 5> tick_labels;  ///< lo to hi.
  int arrow_len = 0;
  int north_space = 0;  ///< Height of the north arrow and its "N" (reserved even when not drawn).
  int bar_y = 0;
  int bar_h = 0;
  // The scale bar under the map (or under the legend too).
  int scale_y = 0;  ///< The bar's top edge.
  int scale_h = 0;
  int length_px = 0;
  std::string length_label;
  cv::Size length_size;
  int img_w = 0;  ///< The whole image.
  int img_h = 0;
};

/// The map's size (throws when too large), the layout unit and the fonts, which scale with the map
/// so text stays legible on large maps.
void LayOutMap(const std::string& path, const GridRaster& raster, const HeatmapStyle& style,
               Layout& lay) {
  const int ppc = style.pixels_per_cell > 0 ? style.pixels_per_cell : AutoPixelsPerCell(raster);
  const long long map_w = static_cast<long long>(raster.cols) * ppc;
  const long long map_h = static_cast<long long>(raster.rows) * ppc;
  if (map_w * map_h > 100'000'000LL || map_w > 30000 || map_h > 30000) {
    BadStyle(path, "the map would be " + std::to_string(map_w) + " x " + std::to_string(map_h) +
                       " px; choose fewer pixels_per_cell");
  }
  lay.map_w = static_cast<int>(map_w);
  lay.map_h = static_cast<int>(map_h);
  lay.px_per_m = ppc / raster.cell_m;
  lay.s = std::clamp(std::sqrt(static_cast<double>(lay.map_w) * lay.map_h) / 850.0, 0.6, 2.5);
  lay.u = std::max(4, Round(10.0 * lay.s));
  lay.text = Font{0.8 * lay.s, std::max(1, Round(1.5 * lay.s))};
  lay.title_font = Font{1.3 * lay.s, std::max(1, Round(2.0 * lay.s))};
  lay.title = ToAscii(style.title);
  lay.unit = ToAscii(style.unit);
  lay.margin = 2 * lay.u;
  lay.map_x = lay.margin;
}

/// The legend column's tick labels and width, and so the image width.
void LayOutColumnWidth(const ColourRange& range, Layout& lay) {
  int label_w = 0;
  for (int i = 0; i < 5; ++i) {
    lay.tick_labels[i] =
        FormatTick(range.lo + (range.hi - range.lo) * i / 4.0, range.hi - range.lo);
    label_w = std::max(label_w, lay.text.Measure(lay.tick_labels[i]).width);
  }
  lay.text_h = lay.text.Measure("0").height;
  lay.bar_w = 2 * lay.u;
  lay.tick_len = lay.u / 2 + 1;
  const int column_w =
      std::max({lay.bar_w + lay.tick_len + lay.u / 2 + label_w,
                lay.unit.empty() ? 0 : lay.text.Measure(lay.unit).width,
                range.any_nodata ? lay.bar_w + lay.u + lay.text.Measure(kNodataLabel).width : 0});
  lay.column_x = lay.map_x + lay.map_w + 3 * lay.u;
  lay.img_w = lay.column_x + column_w + lay.margin;
}

/// The title's font, shrunk until the title fits the image width, and so the map's top edge.
void FitTitle(Layout& lay) {
  int title_base = 0;
  lay.title_size = cv::Size(0, 0);
  if (!lay.title.empty()) {
    while ((lay.title_size = lay.title_font.Measure(lay.title, &title_base)).width >
               lay.img_w - 2 * lay.margin &&
           lay.title_font.scale > 0.3) {
      lay.title_font.scale *= 0.9;
    }
  }
  lay.map_y =
      lay.title.empty() ? lay.margin : lay.margin + lay.title_size.height + title_base + lay.u;
}

/// The legend column's heights; returns its bottom edge.
int LayOutColumnHeight(const ColourRange& range, Layout& lay) {
  lay.arrow_len = 4 * lay.u;
  lay.north_space = lay.text_h + lay.u / 2 + lay.arrow_len + lay.u;
  const int unit_space =
      lay.unit.empty() ? lay.text_h / 2 + 2 : lay.text_h + lay.u + lay.text_h / 2;
  lay.bar_y = lay.map_y + lay.north_space + unit_space;
  const int swatch_space = range.any_nodata ? 2 * lay.u + lay.bar_w : 0;
  lay.bar_h = std::max(lay.map_h - lay.north_space - unit_space - swatch_space, 14 * lay.u);
  return lay.bar_y + lay.bar_h + lay.text_h / 2 + swatch_space;
}

/// The scale bar under the map: a nice length up to a third of the map, label to its right; on a
/// narrow map it may be longer than that and goes below the legend too. Sets the image height.
void LayOutScaleBar(int column_bottom, Layout& lay) {
  double max_len_px = lay.map_w / 3.0;
  bool below_legend = false;
  if (max_len_px < 10 * lay.u) {
    max_len_px = std::max(max_len_px, (lay.img_w - 2 * lay.margin) / 3.0);
    below_legend = true;
  }
  const double length_m = NiceLength(max_len_px / lay.px_per_m);
  lay.length_px = std::max(2, Round(length_m * lay.px_per_m));
  lay.length_label = FormatMetres(length_m);
  int length_base = 0;
  lay.length_size = lay.text.Measure(lay.length_label, &length_base);
  if (lay.map_x + lay.length_px + lay.u + lay.length_size.width > lay.column_x - lay.u) {
    below_legend = true;
  }
  lay.scale_h = lay.u;
  const int map_bottom = lay.map_y + lay.map_h;
  lay.scale_y = (below_legend ? std::max(map_bottom, column_bottom) : map_bottom) + 2 * lay.u;
  lay.img_h = std::max(lay.scale_y + std::max(lay.scale_h, lay.length_size.height + length_base),
                       column_bottom) +
              lay.margin;
}

Layout ComputeLayout(const std::string& path, const GridRaster& raster, const HeatmapStyle& style,
                     const ColourRange& range) {
  Layout lay;
  LayOutMap(path, raster, style, lay);
  LayOutColumnWidth(range, lay);
  FitTitle(lay);
  const int column_bottom = LayOutColumnHeight(range, lay);
  LayOutScaleBar(column_bottom, lay);
  return lay;
}

/// The map: cells as blocks of pixels per cell, in a frame.
void DrawCells(cv::Mat& img, const GridRaster& raster, const ColourMap& colours,
               const Layout& lay) {
  cv::Mat cells(raster.rows, raster.cols, CV_8UC3);
  for (int r = 0; r < raster.rows; ++r) {
    for (int c = 0; c < raster.cols; ++c) {
      const float v = raster.values[static_cast<std::size_t>(r) * raster.cols + c];
      cells.at<cv::Vec3b>(r, c) = IsNodata(v, raster.nodata) ? kNodataColour : colours.OfValue(v);
    }
  }
  cv::Mat map_roi = img(cv::Rect(lay.map_x, lay.map_y, lay.map_w, lay.map_h));
  cv::resize(cells, map_roi, cv::Size(lay.map_w, lay.map_h), 0, 0, cv::INTER_NEAREST);
  cv::rectangle(img, cv::Rect(lay.map_x - 1, lay.map_y - 1, lay.map_w + 2, lay.map_h + 2), kFrame,
                1);
}

/// The title centred over the map (nothing for an empty title).
void DrawTitle(cv::Mat& img, const Layout& lay) {
  if (lay.title.empty()) return;
  const int x = std::max(lay.margin, lay.map_x + (lay.map_w - lay.title_size.width) / 2);
  lay.title_font.Draw(img, lay.title, cv::Point(x, lay.margin + lay.title_size.height), kBlack);
}

/// North arrow: "N" over an upward arrow, centred on the colour bar.
void DrawNorthArrow(cv::Mat& img, const Layout& lay) {
  const int arrow_x = lay.column_x + lay.bar_w / 2;
  const cv::Size n_size = lay.text.Measure("N");
  lay.text.Draw(img, "N", cv::Point(arrow_x - n_size.width / 2, lay.map_y + lay.text_h), kBlack);
  const int arrow_top = lay.map_y + lay.text_h + lay.u / 2;
  cv::arrowedLine(img, cv::Point(arrow_x, arrow_top + lay.arrow_len), cv::Point(arrow_x, arrow_top),
                  kBlack, std::max(2, Round(2.0 * lay.s)), cv::LINE_AA, 0, 0.25);
}

/// The unit, and the colour bar (top = hi, bottom = lo) with its ticks and their labels.
void DrawColourBar(cv::Mat& img, const ColourMap& colours, const Layout& lay) {
  const int x = lay.column_x;
  if (!lay.unit.empty()) {
    lay.text.Draw(img, lay.unit, cv::Point(x, lay.map_y + lay.north_space + lay.text_h));
  }
  for (int y = 0; y < lay.bar_h; ++y) {
    const double f = lay.bar_h > 1 ? 1.0 - static_cast<double>(y) / (lay.bar_h - 1) : 1.0;
    cv::line(img, cv::Point(x, lay.bar_y + y), cv::Point(x + lay.bar_w - 1, lay.bar_y + y),
             cv::Scalar(colours.OfFraction(f)), 1);
  }
  cv::rectangle(img, cv::Rect(x - 1, lay.bar_y - 1, lay.bar_w + 2, lay.bar_h + 2), kFrame, 1);
  for (int i = 0; i < 5; ++i) {
    const int y = lay.bar_y + Round((lay.bar_h - 1) * (1.0 - i / 4.0));
    cv::line(img, cv::Point(x + lay.bar_w, y), cv::Point(x + lay.bar_w + lay.tick_len, y), kFrame,
             1);
    lay.text.Draw(img, lay.tick_labels[i],
                  cv::Point(x + lay.bar_w + lay.tick_len + lay.u / 2, y + lay.text_h / 2));
  }
}

/// A nodata-grey square under the colour bar, labelled "no data".
void DrawNodataSwatch(cv::Mat& img, const Layout& lay) {
  const int y = lay.bar_y + lay.bar_h + lay.text_h / 2 + 2 * lay.u;
  cv::rectangle(img, cv::Rect(lay.column_x, y, lay.bar_w, lay.bar_w), cv::Scalar(kNodataColour),
                cv::FILLED);
  cv::rectangle(img, cv::Rect(lay.column_x - 1, y - 1, lay.bar_w + 2, lay.bar_w + 2), kFrame, 1);
  lay.text.Draw(img, kNodataLabel,
                cv::Point(lay.column_x + lay.bar_w + lay.u, y + (lay.bar_w + lay.text_h) / 2));
}

/// Scale bar: a black and a white half in a black frame, its length to the right.
void DrawScaleBar(cv::Mat& img, const Layout& lay) {
  const int half = lay.length_px / 2;
  cv::rectangle(img, cv::Rect(lay.map_x, lay.scale_y, half, lay.scale_h), kBlack, cv::FILLED);
  cv::rectangle(img, cv::Rect(lay.map_x, lay.scale_y, lay.length_px, lay.scale_h), kBlack,
                std::max(1, lay.u / 5));
  lay.text.Draw(img, lay.length_label,
                cv::Point(lay.map_x + lay.length_px + lay.u,
                          lay.scale_y + (lay.scale_h + lay.length_size.height) / 2));
}

/// Encodes `img` as PNG and writes it atomically to `path`.
void WritePng(const std::string& path, const cv::Mat& img) {
  std::vector<std::uint8_t> png;
  try {
    if (!cv::imencode(".png", img, png)) {
      ThrowForFile(core::ErrorKind::kIo, path, "OpenCV cannot encode the PNG");
    }
  } catch (const cv::Exception& e) {
    ThrowForFile(core::ErrorKind::kIo, path,
                 std::string("OpenCV cannot encode the PNG: ") + e.what());
  }
  core::AtomicFileWriter out(path, /*binary=*/true);
  out.stream().write(reinterpret_cast<const char*>(png.data()),
                     static_cast<std::streamsize>(png.size()));
  out.Commit();
}

}  // namespace

void WriteHeatmapPng(const std::string& path, const GridRaster& raster, const HeatmapStyle& style) {
  CheckRaster(path, raster);
  CheckStyle(path, style);
  const ColourRange range = RangeOf(raster, style);
  const ColourMap colours(range.lo, range.hi);
  const Layout layout = ComputeLayout(path, raster, style, range);

  cv::Mat img(layout.img_h, layout.img_w, CV_8UC3, cv::Scalar(255, 255, 255));
  DrawCells(img, raster, colours, layout);
  DrawTitle(img, layout);
  if (style.north_arrow) DrawNorthArrow(img, layout);
  DrawColourBar(img, colours, layout);
  if (range.any_nodata) DrawNodataSwatch(img, layout);
  DrawScaleBar(img, layout);
  WritePng(path, img);
}

}  // namespace fieldslam::io
