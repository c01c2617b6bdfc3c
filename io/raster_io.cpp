#include "io/raster_io.hpp"

#include <cpl_conv.h>
#include <cpl_error.h>
#include <cpl_string.h>
#include <gdal_priv.h>
#include <ogr_spatialref.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <mutex>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "core/atomic_file.hpp"
#include "core/error.hpp"

namespace fieldslam::io {

namespace {

[[noreturn]] void Throw(core::ErrorKind kind, const std::string& path, const std::string& what) {
  core::ErrorLocation loc;
  loc.file = path;
  throw core::Error(kind, loc, what);
}

void CheckRaster(const std::string& path, const GridRaster& r) {
  const auto bad = [&](const std::string& what) {
    Throw(core::ErrorKind::kInvalidArgument, path, "bad raster: " + what);
  };
  if (r.cols <= 0 || r.rows <= 0) {
    bad("cols and rows must be positive, found " + std::to_string(r.cols) + " x " +
        std::to_string(r.rows));
  }
  if (!(r.cell_m > 0.0) || !std::isfinite(r.cell_m)) {
    bad("cell_m must be a positive finite size, found " + std::to_string(r.cell_m));
  }
  if (!std::isfinite(r.min_x) || !std::isfinite(r.max_y)) bad("min_x and max_y must be finite");
  const std::size_t n = static_cast<std::size_t>(r.cols) * static_cast<std::size_t>(r.rows);
  if (r.values.size() != n) {
    bad(std::to_string(r.values.size()) + " values for " + std::to_string(r.rows) + " rows x " +
        std::to_string(r.cols) + " cols (expected " + std::to_string(n) + ")");
  }
}

bool IsNodata(float v, float nodata) { return std::isnan(v) || v == nodata; }

// ---------------------------------------------------------------------------------------------
// GeoTIFF

void RegisterGdalOnce() {
  static std::once_flag once;
  std::call_once(once, [] { GDALAllRegister(); });
}

/// Silences GDAL's error handler on this thread while alive (GDAL's handler stack is
/// thread-local), and resets the last error so LastError() reports this call's failure only.
class QuietGdal {
 public:
  QuietGdal() {
    CPLPushErrorHandler(CPLQuietErrorHandler);
    CPLErrorReset();
  }
  ~QuietGdal() { CPLPopErrorHandler(); }
  QuietGdal(const QuietGdal&) = delete;
  QuietGdal& operator=(const QuietGdal&) = delete;
  static bool Failed() { return CPLGetLastErrorType() >= CE_Failure; }
  static std::string LastError() {
    const char* msg = CPLGetLastErrorMsg();
    return msg != nullptr && *msg != '\0' ? std::string(": ") + msg : std::string();
  }
};

struct GdalCloser {
  void operator()(GDALDataset* ds) const { GDALClose(GDALDataset::ToHandle(ds)); }
};

/// Removes the temporary file (and any side-car GDAL wrote beside it) unless released.
class TempFileGuard {
 public:
  explicit TempFileGuard(std::string path) : path_(std::move(path)) {}
  ~TempFileGuard() {
    if (path_.empty()) return;
    std::error_code ec;
    std::filesystem::remove(path_, ec);
    std::filesystem::remove(path_ + ".aux.xml", ec);
  }
  TempFileGuard(const TempFileGuard&) = delete;
  TempFileGuard& operator=(const TempFileGuard&) = delete;
  void Release() { path_.clear(); }

 private:
  std::string path_;
};

std::string OrthographicWkt(const std::string& path, const core::Geodetic& origin) {
  if (!std::isfinite(origin.latitude_deg) || !std::isfinite(origin.longitude_deg) ||
      std::abs(origin.latitude_deg) > 90.0 || std::abs(origin.longitude_deg) > 180.0) {
    Throw(core::ErrorKind::kInvalidArgument, path,
          "bad ENU origin: latitude must be in [-90, 90] and longitude in [-180, 180] degrees");
  }
  char proj4[256];
  std::snprintf(proj4, sizeof(proj4),
                "+proj=ortho +lat_0=%.12f +lon_0=%.12f +x_0=0 +y_0=0 +datum=WGS84 +units=m "
                "+no_defs",
                origin.latitude_deg, origin.longitude_deg);
  OGRSpatialReference srs;
  char* wkt = nullptr;
  if (srs.importFromProj4(proj4) != OGRERR_NONE || srs.exportToWkt(&wkt) != OGRERR_NONE ||
      wkt == nullptr) {
    CPLFree(wkt);
    Throw(
        core::ErrorKind::kIo, path,
        std::string("cannot build the orthographic CRS '") + proj4 + "'" + QuietGdal::LastError());
  }
  std::string out(wkt);
  CPLFree(wkt);
  return out;
}

// ---------------------------------------------------------------------------------------------
// Heat map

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

}  // namespace

void WriteGeoTiff(const std::string& path, const GridRaster& raster, const core::Geodetic& origin,
                  const std::string& description) {
  CheckRaster(path, raster);
  RegisterGdalOnce();
  QuietGdal quiet;
  const std::string wkt = OrthographicWkt(path, origin);

  GDALDriver* driver = GetGDALDriverManager()->GetDriverByName("GTiff");
  if (driver == nullptr) Throw(core::ErrorKind::kIo, path, "GDAL has no GTiff driver");

  std::error_code ec;
  const auto parent = std::filesystem::path(path).parent_path();
  if (!parent.empty()) std::filesystem::create_directories(parent, ec);
  const std::string temp_path = path + ".tmp-" + std::to_string(::getpid());
  TempFileGuard guard(temp_path);

  CPLStringList options;
  options.SetNameValue("COMPRESS", "DEFLATE");
  options.SetNameValue("PREDICTOR", "3");  // floating-point predictor
  std::unique_ptr<GDALDataset, GdalCloser> ds(
      driver->Create(temp_path.c_str(), raster.cols, raster.rows, 1, GDT_Float32, options.List()));
  if (!ds) {
    Throw(core::ErrorKind::kIo, path, "GDAL cannot create the GeoTIFF" + QuietGdal::LastError());
  }
  double geotransform[6] = {raster.min_x, raster.cell_m, 0.0, raster.max_y, 0.0, -raster.cell_m};
  GDALRasterBand* band = ds->GetRasterBand(1);
  if (ds->SetGeoTransform(geotransform) != CE_None || ds->SetProjection(wkt.c_str()) != CE_None ||
      band->SetNoDataValue(static_cast<double>(raster.nodata)) != CE_None) {
    Throw(core::ErrorKind::kIo, path,
          "GDAL cannot georeference the GeoTIFF" + QuietGdal::LastError());
  }
  band->SetDescription(description.c_str());
  ds->SetMetadataItem("TIFFTAG_IMAGEDESCRIPTION", description.c_str());
  ds->SetMetadataItem("TIFFTAG_SOFTWARE", "fieldslam");
  // GDAL takes a non-const buffer for both directions; GF_Write only reads it.
  float* data = const_cast<float*>(raster.values.data());
  if (band->RasterIO(GF_Write, 0, 0, raster.cols, raster.rows, data, raster.cols, raster.rows,
                     GDT_Float32, 0, 0) != CE_None) {
    Throw(core::ErrorKind::kIo, path, "GDAL cannot write the values" + QuietGdal::LastError());
  }
  ds.reset();  // flushes and closes; GDAL 3.6's GDALClose reports failure only as the last error
  if (QuietGdal::Failed()) {
    Throw(core::ErrorKind::kIo, path, "GDAL failed writing the GeoTIFF" + QuietGdal::LastError());
  }
  if (std::filesystem::exists(temp_path + ".aux.xml", ec)) {
    Throw(core::ErrorKind::kIo, path,
          "GDAL could not store the georeferencing inside the GeoTIFF (it wrote a side-car)");
  }
  std::filesystem::rename(temp_path, path, ec);
  if (ec) {
    Throw(core::ErrorKind::kIo, path, "cannot move the finished file into place: " + ec.message());
  }
  guard.Release();
}

void WriteHeatmapPng(const std::string& path, const GridRaster& raster, const HeatmapStyle& style) {
  CheckRaster(path, raster);
  const auto bad_style = [&](const std::string& what) {
    Throw(core::ErrorKind::kInvalidArgument, path, "bad heat map style: " + what);
  };
  if ((style.min && !std::isfinite(*style.min)) || (style.max && !std::isfinite(*style.max))) {
    bad_style("min and max must be finite");
  }
  if (style.min && style.max && *style.min > *style.max) bad_style("min > max");
  if (style.pixels_per_cell < 0) bad_style("pixels_per_cell < 0");

  // Colour range: the style's, else the data's (else [0, 1] for a grid without data).
  double data_lo = INFINITY, data_hi = -INFINITY;
  bool any_nodata = false;
  for (float v : raster.values) {
    if (IsNodata(v, raster.nodata) || !std::isfinite(v)) {
      any_nodata = any_nodata || IsNodata(v, raster.nodata);
      continue;
    }
    data_lo = std::min(data_lo, static_cast<double>(v));
    data_hi = std::max(data_hi, static_cast<double>(v));
  }
  if (data_lo > data_hi) data_lo = 0.0, data_hi = 1.0;
  double lo = style.min.value_or(style.max ? std::min(data_lo, *style.max) : data_lo);
  double hi = style.max.value_or(std::max(data_hi, lo));
  if (!(hi > lo)) hi = lo + (lo == 0.0 ? 1.0 : std::abs(lo) * 0.01);  // a constant grid

  const int ppc = style.pixels_per_cell > 0 ? style.pixels_per_cell : AutoPixelsPerCell(raster);
  const long long map_w = static_cast<long long>(raster.cols) * ppc;
  const long long map_h = static_cast<long long>(raster.rows) * ppc;
  if (map_w * map_h > 100'000'000LL || map_w > 30000 || map_h > 30000) {
    bad_style("the map would be " + std::to_string(map_w) + " x " + std::to_string(map_h) +
              " px; choose fewer pixels_per_cell");
  }
  const int W = static_cast<int>(map_w), H = static_cast<int>(map_h);

  // Viridis lookup table: row i is the colour of fraction i / 255.
  cv::Mat ramp(256, 1, CV_8UC1);
  for (int i = 0; i < 256; ++i) ramp.at<std::uint8_t>(i) = static_cast<std::uint8_t>(i);
  cv::Mat lut;
  cv::applyColorMap(ramp, lut, cv::COLORMAP_VIRIDIS);
  const cv::Vec3b kNodataColour(215, 215, 215);
  const auto colour_of = [&](double v) {
    const double f = std::clamp((v - lo) / (hi - lo), 0.0, 1.0);
    return lut.at<cv::Vec3b>(Round(f * 255.0));
  };

  // Sizes scale with the map so text stays legible on large maps.
  const double s = std::clamp(std::sqrt(static_cast<double>(W) * H) / 850.0, 0.6, 2.5);
  const int u = std::max(4, Round(10.0 * s));  // layout unit, px
  Font text{0.8 * s, std::max(1, Round(1.5 * s))};
  Font title_font{1.3 * s, std::max(1, Round(2.0 * s))};
  const std::string title = ToAscii(style.title);
  const std::string unit = ToAscii(style.unit);
  const cv::Scalar kFrame(90, 90, 90), kBlack(0, 0, 0);

  const int margin = 2 * u;
  const int map_x = margin;
  // Right column, top to bottom: north arrow, unit, colour bar with tick labels, nodata swatch.
  std::string tick_labels[5];
  int label_w = 0;
  for (int i = 0; i < 5; ++i) {
    tick_labels[i] = FormatTick(lo + (hi - lo) * i / 4.0, hi - lo);
    label_w = std::max(label_w, text.Measure(tick_labels[i]).width);
  }
  const int text_h = text.Measure("0").height;
  const int bar_w = 2 * u;
  const int tick_len = u / 2 + 1;
  const std::string nodata_label = "no data";
  const int column_w =
      std::max({bar_w + tick_len + u / 2 + label_w, unit.empty() ? 0 : text.Measure(unit).width,
                any_nodata ? bar_w + u + text.Measure(nodata_label).width : 0});
  const int column_x = map_x + W + 3 * u;
  const int img_w = column_x + column_w + margin;

  // Title: shrunk until it fits the image width.
  int title_base = 0;
  cv::Size title_size(0, 0);
  if (!title.empty()) {
    while ((title_size = title_font.Measure(title, &title_base)).width > img_w - 2 * margin &&
           title_font.scale > 0.3) {
      title_font.scale *= 0.9;
    }
  }
  const int map_y = title.empty() ? margin : margin + title_size.height + title_base + u;

  const int arrow_len = 4 * u;
  const int north_space = text_h + u / 2 + arrow_len + u;
  const int unit_space = unit.empty() ? text_h / 2 + 2 : text_h + u + text_h / 2;
  const int bar_y = map_y + north_space + unit_space;
  const int swatch_space = any_nodata ? 2 * u + bar_w : 0;
  const int bar_h = std::max(H - north_space - unit_space - swatch_space, 14 * u);
  const int column_bottom = bar_y + bar_h + text_h / 2 + swatch_space;

  // Scale bar under the map: a nice length up to a third of the map, label to its right; on a
  // narrow map it may be longer than that and goes below the legend too.
  const double px_per_m = ppc / raster.cell_m;
  double max_len_px = W / 3.0;
  bool below_legend = false;
  if (max_len_px < 10 * u) {
    max_len_px = std::max(max_len_px, (img_w - 2 * margin) / 3.0);
    below_legend = true;
  }
  const double length_m = NiceLength(max_len_px / px_per_m);
  const int length_px = std::max(2, Round(length_m * px_per_m));
  const std::string length_label = FormatMetres(length_m);
  int length_base = 0;
  const cv::Size length_size = text.Measure(length_label, &length_base);
  if (map_x + length_px + u + length_size.width > column_x - u) below_legend = true;
  const int scale_h = u;
  const int row_y = (below_legend ? std::max(map_y + H, column_bottom) : map_y + H) + 2 * u;
  const int img_h =
      std::max(row_y + std::max(scale_h, length_size.height + length_base), column_bottom) + margin;

  cv::Mat img(img_h, img_w, CV_8UC3, cv::Scalar(255, 255, 255));

  // The map: cells as ppc x ppc blocks.
  cv::Mat cells(raster.rows, raster.cols, CV_8UC3);
  for (int r = 0; r < raster.rows; ++r) {
    for (int c = 0; c < raster.cols; ++c) {
      const float v = raster.values[static_cast<std::size_t>(r) * raster.cols + c];
      cells.at<cv::Vec3b>(r, c) = IsNodata(v, raster.nodata) ? kNodataColour : colour_of(v);
    }
  }
  cv::Mat map_roi = img(cv::Rect(map_x, map_y, W, H));
  cv::resize(cells, map_roi, cv::Size(W, H), 0, 0, cv::INTER_NEAREST);
  cv::rectangle(img, cv::Rect(map_x - 1, map_y - 1, W + 2, H + 2), kFrame, 1);

  if (!title.empty()) {
    title_font.Draw(
        img, title,
        cv::Point(std::max(margin, map_x + (W - title_size.width) / 2), margin + title_size.height),
        kBlack);
  }

  // North arrow: "N" over an upward arrow, centred on the colour bar.
  if (style.north_arrow) {
    const int arrow_x = column_x + bar_w / 2;
    const cv::Size n_size = text.Measure("N");
    text.Draw(img, "N", cv::Point(arrow_x - n_size.width / 2, map_y + text_h), kBlack);
    const int arrow_top = map_y + text_h + u / 2;
    cv::arrowedLine(img, cv::Point(arrow_x, arrow_top + arrow_len), cv::Point(arrow_x, arrow_top),
                    kBlack, std::max(2, Round(2.0 * s)), cv::LINE_AA, 0, 0.25);
  }

  // Colour bar: top = hi, bottom = lo.
  if (!unit.empty()) text.Draw(img, unit, cv::Point(column_x, map_y + north_space + text_h));
  for (int y = 0; y < bar_h; ++y) {
    const double f = bar_h > 1 ? 1.0 - static_cast<double>(y) / (bar_h - 1) : 1.0;
    cv::line(img, cv::Point(column_x, bar_y + y), cv::Point(column_x + bar_w - 1, bar_y + y),
             cv::Scalar(lut.at<cv::Vec3b>(Round(f * 255.0))), 1);
  }
  cv::rectangle(img, cv::Rect(column_x - 1, bar_y - 1, bar_w + 2, bar_h + 2), kFrame, 1);
  for (int i = 0; i < 5; ++i) {
    const int y = bar_y + Round((bar_h - 1) * (1.0 - i / 4.0));
    cv::line(img, cv::Point(column_x + bar_w, y), cv::Point(column_x + bar_w + tick_len, y), kFrame,
             1);
    text.Draw(img, tick_labels[i], cv::Point(column_x + bar_w + tick_len + u / 2, y + text_h / 2));
  }
  if (any_nodata) {
    const int y = bar_y + bar_h + text_h / 2 + 2 * u;
    cv::rectangle(img, cv::Rect(column_x, y, bar_w, bar_w), cv::Scalar(kNodataColour), cv::FILLED);
    cv::rectangle(img, cv::Rect(column_x - 1, y - 1, bar_w + 2, bar_w + 2), kFrame, 1);
    text.Draw(img, nodata_label, cv::Point(column_x + bar_w + u, y + (bar_w + text_h) / 2));
  }

  // Scale bar: a black and a white half in a black frame, its length to the right.
  const int half = length_px / 2;
  cv::rectangle(img, cv::Rect(map_x, row_y, half, scale_h), kBlack, cv::FILLED);
  cv::rectangle(img, cv::Rect(map_x, row_y, length_px, scale_h), kBlack, std::max(1, u / 5));
  text.Draw(img, length_label,
            cv::Point(map_x + length_px + u, row_y + (scale_h + length_size.height) / 2));

  std::vector<std::uint8_t> png;
  try {
    if (!cv::imencode(".png", img, png)) {
      Throw(core::ErrorKind::kIo, path, "OpenCV cannot encode the PNG");
    }
  } catch (const cv::Exception& e) {
    Throw(core::ErrorKind::kIo, path, std::string("OpenCV cannot encode the PNG: ") + e.what());
  }
  core::AtomicFileWriter out(path, /*binary=*/true);
  out.stream().write(reinterpret_cast<const char*>(png.data()),
                     static_cast<std::streamsize>(png.size()));
  out.Commit();
}

}  // namespace fieldslam::io
