#include "mappers/semantic/label_source.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <unordered_map>

#include "core/error.hpp"

namespace fieldslam::mappers::semantic {
namespace {

class ImageLabelSource final : public LabelSource {
 public:
  ImageLabelSource(const ClassTable& table, double confidence)
      : classes_(table.size()),
        none_(table.none().value_or(-1)),
        confidence_(static_cast<float>(confidence)) {}
  const char* image_kind() const override { return "label"; }
  void Label(const LabelFrame& frame, std::vector<PointLabel>* out,
             LabelProblems* problems) override {
    const auto& image = std::get<std::shared_ptr<const core::LabelImage>>(*frame.image)->labels;
    out->assign(frame.visible->size(), PointLabel{});
    for (std::size_t k = 0; k < frame.visible->size(); ++k) {
      const ProjectedPoint& q = (*frame.visible)[k];
      const int id =
          image.at(static_cast<int>(std::lround(q.v)), static_cast<int>(std::lround(q.u)));
      if (id >= classes_) {
        ++problems->ids_outside_table;
        continue;
      }
      if (id == none_) continue;
      (*out)[k] = {id, confidence_};
    }
  }

 private:
  int classes_;
  int none_;
  float confidence_;
};

int Required(const ClassTable& table, const char* name) {
  const auto id = table.Find(name);
  if (!id)
    throw core::Error(core::ErrorKind::kConfig, core::ErrorLocation{},
                      std::string("semantic: the classical labeler needs a class named '") + name +
                          "' in the class table");
  return *id;
}

std::uint64_t CellKey(std::int64_t ix, std::int64_t iy) {
  return (static_cast<std::uint64_t>(ix) << 32) ^ static_cast<std::uint32_t>(iy);
}

std::uint64_t CellKey(float x, float y, float inv) {
  return CellKey(static_cast<std::int64_t>(std::floor(x * inv)),
                 static_cast<std::int64_t>(std::floor(y * inv)));
}

// Stems are looked for up to this height above the ground (crowns start higher), m.
constexpr float kStemMaxHeightM = 6.0f;

class ClassicalLabeler final : public LabelSource {
 public:
  ClassicalLabeler(const ClassTable& table, const ClassicalOptions& o)
      : o_(o),
        ground_(Required(table, "ground")),
        fuel_(Required(table, "fuel")),
        crown_(Required(table, "crown")),
        trunk_(Required(table, "trunk")) {}
  const char* image_kind() const override { return "color"; }
  void Label(const LabelFrame& frame, std::vector<PointLabel>* out,
             LabelProblems* /*problems*/) override {
    const auto& image = *std::get<std::shared_ptr<const core::ColorImage>>(*frame.image);
    Heights(frame);
    StemColumns(frame);
    out->assign(frame.visible->size(), PointLabel{});
    const float inv_trunk = static_cast<float>(1.0 / o_.trunk_cell_m);
    const float span = static_cast<float>(o_.max_confidence - 0.5);
    for (std::size_t k = 0; k < frame.visible->size(); ++k) {
      const ProjectedPoint& q = (*frame.visible)[k];
      const std::size_t px = (static_cast<std::size_t>(std::lround(q.v)) * image.width +
                              static_cast<std::size_t>(std::lround(q.u))) *
                             3;
      const float r = image.rgb[px], g = image.rgb[px + 1], b = image.rgb[px + 2];
      const float exg = (2.0f * g - r - b) / std::max(1.0f, r + g + b);
      const float cut = exg - static_cast<float>(o_.exg_threshold);
      const float h = height_[q.index];
      const float confidence = 0.5f + span * std::min(1.0f, std::abs(cut) / 0.1f);
      int label = -1;
      if (cut > 0.0f) {
        label = h < o_.fuel_max_height_m ? fuel_ : crown_;
      } else if (h < o_.ground_max_height_m) {
        label = ground_;
      } else {
        const Eigen::Vector3f p = frame.R_up_body * (*frame.points)[q.index];
        const auto it = stem_.find(CellKey(p.x(), p.y(), inv_trunk));
        if (it != stem_.end() && it->second.max - it->second.min >= o_.trunk_min_extent_m)
          label = trunk_;
      }
      (*out)[k] = {label, confidence};
    }
  }

 private:
  struct Span {
    float min = std::numeric_limits<float>::infinity();
    float max = -std::numeric_limits<float>::infinity();
  };

  // Height of every point above the lowest points of its ground cell; a cell's ground is
  // also held below its neighbours' ground + one cell at 30 deg, so a cell of canopy hits
  // only does not lift the ground.
  void Heights(const LabelFrame& frame) {
    const float inv = static_cast<float>(1.0 / o_.ground_cell_m);
    lowest_.clear();
    up_.resize(frame.points->size());
    for (std::size_t i = 0; i < frame.points->size(); ++i) {
      up_[i] = frame.R_up_body * (*frame.points)[i];
      float& z = lowest_
                     .try_emplace(CellKey(up_[i].x(), up_[i].y(), inv),
                                  std::numeric_limits<float>::infinity())
                     .first->second;
      z = std::min(z, up_[i].z());
    }
    const float rise = static_cast<float>(o_.ground_cell_m * std::tan(30.0 * M_PI / 180.0));
    height_.resize(frame.points->size());
    for (std::size_t i = 0; i < up_.size(); ++i) {
      const auto ix = static_cast<std::int64_t>(std::floor(up_[i].x() * inv));
      const auto iy = static_cast<std::int64_t>(std::floor(up_[i].y() * inv));
      float ground = std::numeric_limits<float>::infinity();
      for (std::int64_t dy = -1; dy <= 1; ++dy)
        for (std::int64_t dx = -1; dx <= 1; ++dx) {
          const auto it = lowest_.find(CellKey(ix + dx, iy + dy));
          if (it == lowest_.end()) continue;
          ground = std::min(ground, it->second + (dx == 0 && dy == 0 ? 0.0f : rise));
        }
      height_[i] = up_[i].z() - ground;
    }
  }

  // Vertical extent of the non-ground points per trunk column (heights known).
  void StemColumns(const LabelFrame& frame) {
    const float inv = static_cast<float>(1.0 / o_.trunk_cell_m);
    stem_.clear();
    for (std::size_t i = 0; i < up_.size(); ++i) {
      if (height_[i] < o_.ground_max_height_m || height_[i] > kStemMaxHeightM) continue;
      Span& s = stem_[CellKey(up_[i].x(), up_[i].y(), inv)];
      s.min = std::min(s.min, up_[i].z());
      s.max = std::max(s.max, up_[i].z());
    }
    (void)frame;
  }

  ClassicalOptions o_;
  int ground_, fuel_, crown_, trunk_;
  std::vector<Eigen::Vector3f> up_;
  std::vector<float> height_;
  std::unordered_map<std::uint64_t, float> lowest_;
  std::unordered_map<std::uint64_t, Span> stem_;
};

}  // namespace

std::unique_ptr<LabelSource> MakeImageLabelSource(const ClassTable& table, double confidence) {
  return std::make_unique<ImageLabelSource>(table, confidence);
}

std::unique_ptr<LabelSource> MakeClassicalLabeler(const ClassTable& table,
                                                  const ClassicalOptions& options) {
  return std::make_unique<ClassicalLabeler>(table, options);
}

}  // namespace fieldslam::mappers::semantic
