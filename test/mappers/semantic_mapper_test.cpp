// mappers/semantic: the semantic mapper end to end on a synthetic scene (semantic_mapper.hpp).
// The label camera looks along the body's x at a plane of points 5 m ahead; its label image is
// fuel on the left half and ground on the right. A revision of one keyframe's pose re-places
// that keyframe's labeled voxels by exactly the correction and leaves the others; bad input (a
// label image of the wrong size, class ids outside the table, a missing label frame) is warned
// about naming the frame or keyframe and the other keyframes are still labeled; a camera without
// extrinsics, a bad class table and a confusion matrix of the wrong size fail the constructor
// with typed errors; WriteLayers writes the three files with the voxel counts per class.
#include "mappers/semantic/semantic_mapper.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <array>
#include <cmath>
#include <filesystem>
#include <map>
#include <sstream>
#include <string>

#include "core/error.hpp"
#include "io/labeled_cloud_io.hpp"
#include "test/support/files.hpp"

namespace fieldslam::mappers::semantic {
namespace {

constexpr int kFuel = 8;
constexpr int kGround = 1;
constexpr int kWidth = 64;
constexpr int kHeight = 48;
constexpr double kVoxel = 0.1;
constexpr std::size_t kPlanePoints = 60 * 44;   // per keyframe, half fuel, half ground
constexpr core::Timestamp kStep = 100'000'000;  // 0.1 s between keyframes

// Camera axes in the body: x_cam = -y_body, y_cam = -z_body, z_cam = x_body (looking forward).
core::SE3 BodyCamera() {
  Eigen::Matrix3d R;
  R << 0, 0, 1, -1, 0, 0, 0, -1, 0;
  return core::SE3(R, Eigen::Vector3d(0.1, 0.0, 0.0));
}

core::SensorRigCalibration Calibration(bool extrinsics = true) {
  core::SensorRigCalibration c;
  core::CameraIntrinsics k;
  k.fx = k.fy = 50.0;
  k.cx = 31.5;  // the optical axis between columns 31 (fuel) and 32 (ground)
  k.cy = 23.5;
  k.width = kWidth;
  k.height = kHeight;
  c.cameras["label0"] = k;
  c.cameras["cam0"] = k;
  if (extrinsics) c.T_body_sensor["label0"] = BodyCamera();
  return c;
}

SemanticOptions Options() {
  SemanticOptions o;
  o.voxel_size_m = kVoxel;  // one plane point per voxel, each at a voxel centre
  return o;
}

// The plane 5.05 m in front of the camera (5.15 m ahead of the body), points 0.1 m apart at
// voxel centres, never on a pixel boundary; camera x < 0 (body y > 0) is the fuel half.
std::vector<Eigen::Vector3f> PlaneBody() {
  const core::SE3 T = BodyCamera();
  std::vector<Eigen::Vector3f> out;
  for (int i = -30; i < 30; ++i)
    for (int j = -22; j < 22; ++j)
      out.push_back((T * Eigen::Vector3d(0.05 + 0.1 * i, 0.05 + 0.1 * j, 5.05)).cast<float>());
  return out;
}

core::KeyframeData Keyframe(std::int64_t id, std::vector<Eigen::Vector3f> points = PlaneBody()) {
  core::KeyframeData d;
  d.keyframe_id = id;
  d.stamp_ns = id * kStep;
  d.source = "lidar";
  d.points_body = std::make_shared<const std::vector<Eigen::Vector3f>>(std::move(points));
  return d;
}

std::string PathOf(core::Timestamp stamp) {
  return "mav0/label0/data/" + std::to_string(stamp) + ".png";
}

// A label image: left half `left`, right half `right`.
core::Measurement Image(core::Timestamp stamp, int left = kFuel, int right = kGround,
                        int width = kWidth, int height = kHeight) {
  auto image = std::make_shared<core::LabelImage>();
  image->stamp_ns = stamp;
  image->path = PathOf(stamp);
  image->labels.width = width;
  image->labels.height = height;
  image->labels.pixels.resize(static_cast<std::size_t>(width) * height);
  for (int r = 0; r < height; ++r)
    for (int c = 0; c < width; ++c)
      image->labels.pixels[static_cast<std::size_t>(r) * width + c] =
          static_cast<std::uint8_t>(c < width / 2 ? left : right);
  return std::shared_ptr<const core::LabelImage>(std::move(image));
}

core::KeyframePose Pose(std::int64_t id, const core::SE3& T, int revision) {
  core::KeyframePose p;
  p.id = id;
  p.stamp_ns = id * kStep;
  p.T_world_body = T;
  p.revision = revision;
  return p;
}

core::SE3 Yaw90(const Eigen::Vector3d& t) {
  return core::SE3(Eigen::Quaterniond(Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitZ())), t);
}

using VoxelKey = std::array<long, 3>;

VoxelKey KeyOf(const Eigen::Vector3d& center) {
  return {std::lround(center.x() / kVoxel - 0.5), std::lround(center.y() / kVoxel - 0.5),
          std::lround(center.z() / kVoxel - 0.5)};
}

// The voxels' labels by cell, split at x = `split` (keyframe 0 left of it, keyframe 1 right).
struct Split {
  std::map<VoxelKey, int> left, right;
};
Split SplitAt(const std::vector<SemanticVoxel>& voxels, double split) {
  Split s;
  for (const auto& v : voxels) (v.center.x() < split ? s.left : s.right)[KeyOf(v.center)] = v.label;
  return s;
}

std::size_t Warnings(const core::MemoryLogger& log) { return log.Count(core::LogLevel::kWarning); }

struct Fixture {
  std::shared_ptr<core::MemoryLogger> log = std::make_shared<core::MemoryLogger>();
  SemanticMapper mapper;
  explicit Fixture(const SemanticOptions& o = Options(),
                   const core::SensorRigCalibration& c = Calibration())
      : mapper(o, c, log) {}
};

TEST(SemanticMapper, ARevisionRePlacesOneKeyframesVoxelsByExactlyTheCorrection) {
  Fixture f;
  f.mapper.AddImage(Image(0));
  f.mapper.AddKeyframeData(Keyframe(0));
  f.mapper.AddImage(Image(kStep));
  f.mapper.AddKeyframeData(Keyframe(1));
  const core::SE3 T0(Eigen::Quaterniond::Identity(), Eigen::Vector3d(0.0, 0.0, 1.0));
  const core::SE3 T1 = Yaw90(Eigen::Vector3d(20.0, 0.0, 1.0));
  f.mapper.UpdatePoses({Pose(0, T0, 0), Pose(1, T1, 0)});
  f.mapper.Flush();
  ASSERT_EQ(f.mapper.labeled_keyframes(), 2u);

  std::size_t placed = 0;
  const std::vector<SemanticVoxel> before = f.mapper.WorldVoxels(&placed);
  EXPECT_EQ(placed, 2u);
  ASSERT_EQ(before.size(), 2 * kPlanePoints);
  const Split b = SplitAt(before, 10.0);
  ASSERT_EQ(b.left.size(), kPlanePoints);
  ASSERT_EQ(b.right.size(), kPlanePoints);
  // Keyframe 1 sits at x = 20 turned 90 deg: its plane is 5.15 m north, spanning x 17..23;
  // the fuel half (body y > 0) lies west of x = 20.
  for (const auto& [key, label] : b.right) {
    const double x = (static_cast<double>(key[0]) + 0.5) * kVoxel;
    EXPECT_EQ(label, x < 20.0 ? kFuel : kGround) << "x " << x;
  }

  // Revision 1 of keyframe 1: 2 m east.
  const core::SE3 T1_moved = Yaw90(Eigen::Vector3d(22.0, 0.0, 1.0));
  f.mapper.UpdatePoses({Pose(1, T1_moved, 1)});
  const std::vector<SemanticVoxel> after = f.mapper.WorldVoxels(&placed);
  EXPECT_EQ(placed, 2u);
  ASSERT_EQ(after.size(), before.size());
  const Split a = SplitAt(after, 10.0);
  EXPECT_EQ(a.left, b.left);  // keyframe 0 unchanged
  ASSERT_EQ(a.right.size(), b.right.size());
  const long shift = std::lround(2.0 / kVoxel);
  for (const auto& [key, label] : b.right) {
    const auto it = a.right.find({key[0] + shift, key[1], key[2]});
    ASSERT_NE(it, a.right.end()) << "voxel " << key[0] << " " << key[1] << " " << key[2];
    EXPECT_EQ(it->second, label);
  }
  // Nothing left at the old place: no voxel west of the moved plane's edge (x = 19).
  for (const auto& [key, label] : a.right) EXPECT_GE(key[0], 190) << "left behind: " << key[0];
  // The centres moved by exactly the correction.
  for (std::size_t n = 0; n < before.size(); ++n) {
    if (before[n].center.x() < 10.0) continue;
    const Eigen::Vector3d moved = before[n].center + Eigen::Vector3d(2.0, 0.0, 0.0);
    bool found = false;
    for (const auto& v : after)
      if ((v.center - moved).norm() < 1e-9) found = v.label == before[n].label;
    ASSERT_TRUE(found) << before[n].center.transpose();
  }
  // An older revision arriving late changes nothing.
  f.mapper.UpdatePoses({Pose(1, T1, 0)});
  EXPECT_EQ(SplitAt(f.mapper.WorldVoxels(), 10.0).right, a.right);
  EXPECT_EQ(Warnings(*f.log), 0u);
}

TEST(SemanticMapper, ALabelImageOfTheWrongSizeIsWarnedAboutAndItsKeyframeNotLabeled) {
  Fixture f;
  const core::Timestamp t7 = 7 * kStep, t8 = 8 * kStep;
  f.mapper.AddImage(Image(t7, kFuel, kGround, 32, 24));
  f.mapper.AddKeyframeData(Keyframe(7));
  f.mapper.AddImage(Image(t8));
  f.mapper.AddKeyframeData(Keyframe(8));
  f.mapper.Flush();
  EXPECT_EQ(f.mapper.labeled_keyframes(), 1u);  // keyframe 8 only
  ASSERT_EQ(Warnings(*f.log), 1u);
  const std::string w = f.log->records().back().message;
  EXPECT_NE(w.find(PathOf(t7)), std::string::npos) << w;
  EXPECT_NE(w.find("t=0.700 s"), std::string::npos) << w;
  EXPECT_NE(w.find("32 x 24"), std::string::npos) << w;
  EXPECT_NE(w.find("keyframe 7 not labeled"), std::string::npos) << w;
  EXPECT_EQ(f.mapper.Diagnostics().at("frames_rejected"), 1.0);
  f.mapper.UpdatePoses({Pose(7, core::SE3(), 0), Pose(8, core::SE3(), 0)});
  EXPECT_EQ(f.mapper.WorldVoxels().size(), kPlanePoints);
  // A second bad frame is counted, not warned again.
  f.mapper.AddImage(Image(9 * kStep, kFuel, kGround, kWidth, kHeight + 1));
  f.mapper.AddKeyframeData(Keyframe(9));
  f.mapper.Flush();
  EXPECT_EQ(f.mapper.labeled_keyframes(), 1u);
  EXPECT_EQ(Warnings(*f.log), 1u);
  EXPECT_EQ(f.mapper.Diagnostics().at("frames_rejected"), 2.0);
}

TEST(SemanticMapper, ClassIdsOutsideTheTableAreWarnedAboutAndOnlyThosePointsUnlabeled) {
  Fixture f;
  const core::Timestamp t = 20 * kStep;
  f.mapper.AddImage(Image(t, 200, kGround));
  f.mapper.AddKeyframeData(Keyframe(20));
  f.mapper.Flush();
  EXPECT_EQ(f.mapper.labeled_keyframes(), 1u);
  ASSERT_EQ(Warnings(*f.log), 1u);
  const std::string w = f.log->records().back().message;
  EXPECT_NE(w.find("t=2.000 s"), std::string::npos) << w;
  EXPECT_NE(w.find(std::to_string(kPlanePoints / 2) + " labeled points with class ids outside"),
            std::string::npos)
      << w;
  f.mapper.UpdatePoses({Pose(20, core::SE3(), 0)});
  const std::vector<SemanticVoxel> voxels = f.mapper.WorldVoxels();
  ASSERT_EQ(voxels.size(), kPlanePoints / 2);
  for (const auto& v : voxels) {
    EXPECT_EQ(v.label, kGround);
    EXPECT_LT(v.center.y(), 0.0);  // the ground half (camera right = body -y)
  }
}

TEST(SemanticMapper, AMissingLabelFrameIsWarnedAboutNamingTheKeyframeOthersStillLabeled) {
  Fixture f;
  f.mapper.AddImage(Image(0));
  f.mapper.AddKeyframeData(Keyframe(0));
  f.mapper.AddKeyframeData(Keyframe(1));  // its image (t = 0.1 s) never comes
  f.mapper.AddImage(Image(2 * kStep));
  f.mapper.AddKeyframeData(Keyframe(2));
  f.mapper.Flush();
  EXPECT_EQ(f.mapper.labeled_keyframes(), 2u);
  ASSERT_EQ(Warnings(*f.log), 1u);
  const std::string w = f.log->records().back().message;
  EXPECT_NE(w.find("keyframe 1 (t=0.100 s) has no label image within 0.05 s"), std::string::npos)
      << w;
  EXPECT_EQ(f.mapper.Diagnostics().at("keyframes_without_image"), 1.0);
  f.mapper.UpdatePoses(
      {Pose(0, core::SE3(), 0), Pose(1, core::SE3(), 0),
       Pose(2, core::SE3(Eigen::Quaterniond::Identity(), Eigen::Vector3d(0, 0, 10)), 0)});
  std::size_t placed = 0;
  EXPECT_EQ(f.mapper.WorldVoxels(&placed).size(), 2 * kPlanePoints);
  EXPECT_EQ(placed, 2u);
}

TEST(SemanticMapper, ACameraWithoutExtrinsicsIsAConfigErrorNamingTheCamera) {
  const auto log = std::make_shared<core::MemoryLogger>();
  const core::Error e = test::Catch([&] { SemanticMapper m(Options(), Calibration(false), log); });
  EXPECT_EQ(e.kind(), core::ErrorKind::kConfig);
  EXPECT_NE(e.message().find("'label0'"), std::string::npos) << e.what();
  EXPECT_NE(e.message().find("extrinsics"), std::string::npos) << e.what();
  // A named camera the dataset does not calibrate.
  SemanticOptions o = Options();
  o.camera = "label1";
  const core::Error named = test::Catch([&] { SemanticMapper m(o, Calibration(), log); });
  EXPECT_EQ(named.kind(), core::ErrorKind::kConfig);
  EXPECT_NE(named.message().find("'label1'"), std::string::npos) << named.what();
  // cam0's extrinsics stand in for label0's.
  core::SensorRigCalibration cam0 = Calibration(false);
  cam0.T_body_sensor["cam0"] = BodyCamera();
  EXPECT_NO_THROW([&] { SemanticMapper m(Options(), cam0, log); }());
}

class TempDir {
 public:
  explicit TempDir(const std::string& name)
      : path_(std::filesystem::temp_directory_path() /
              ("fieldslam_" + name + "_" + std::to_string(::getpid()))) {
    std::filesystem::remove_all(path_);
    std::filesystem::create_directories(path_);
  }
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  std::string File(const std::string& name) const { return (path_ / name).string(); }
  std::string path() const { return path_.string(); }

 private:
  std::filesystem::path path_;
};

TEST(SemanticClassTable, ARepeatedIdOrANonNumberIsAnInputErrorNamingFileAndLine) {
  const TempDir dir("semantic_classes");
  const std::string repeated = dir.File("repeated.csv");
  test::WriteBytes(repeated, "id,name\n0,none\n1,ground\n# comment\n1,fuel\n");
  core::Error e = test::Catch([&] { ClassTable::FromCsv(repeated); });
  EXPECT_EQ(e.kind(), core::ErrorKind::kInput);
  EXPECT_NE(std::string(e.what()).find(repeated + ":5:"), std::string::npos) << e.what();
  EXPECT_NE(e.message().find("repeated"), std::string::npos) << e.what();

  const std::string word = dir.File("word.csv");
  test::WriteBytes(word, "id,name,r,g,b\n0,none,0,0,0\none,ground,1,2,3\n");
  e = test::Catch([&] { ClassTable::FromCsv(word); });
  EXPECT_EQ(e.kind(), core::ErrorKind::kInput);
  EXPECT_NE(std::string(e.what()).find(word + ":3:"), std::string::npos) << e.what();
  EXPECT_NE(e.message().find("'one'"), std::string::npos) << e.what();

  const std::string colour = dir.File("colour.csv");
  test::WriteBytes(colour, "id,name,r,g,b\n0,none,0,0,0\n1,ground,1,2.5,3\n");
  e = test::Catch([&] { ClassTable::FromCsv(colour); });
  EXPECT_EQ(e.kind(), core::ErrorKind::kInput);
  EXPECT_NE(std::string(e.what()).find(colour + ":3:"), std::string::npos) << e.what();

  // Through the mapper's options the same error reaches the caller.
  SemanticOptions o = Options();
  o.classes_file = repeated;
  e = test::Catch(
      [&] { SemanticMapper m(o, Calibration(), std::make_shared<core::MemoryLogger>()); });
  EXPECT_EQ(e.kind(), core::ErrorKind::kInput);
  EXPECT_NE(std::string(e.what()).find(repeated + ":5:"), std::string::npos) << e.what();

  // A good table with a gap keeps the unnamed id.
  const std::string good = dir.File("good.csv");
  test::WriteBytes(good, "id,name,r,g,b\n0,none,0,0,0\n2,fuel,230,200,40\n");
  const ClassTable t = ClassTable::FromCsv(good);
  ASSERT_EQ(t.size(), 3);
  EXPECT_EQ(t.at(1).name, "class_1");
  EXPECT_EQ(t.Find("fuel"), 2);
  EXPECT_EQ(t.none(), 0);
}

TEST(SemanticMapper, AConfusionMatrixOfTheWrongSizeIsAConfigError) {
  SemanticOptions o = Options();
  o.confusion_matrix.assign(4, 0.25);
  const core::Error e = test::Catch(
      [&] { SemanticMapper m(o, Calibration(), std::make_shared<core::MemoryLogger>()); });
  EXPECT_EQ(e.kind(), core::ErrorKind::kConfig);
  EXPECT_NE(e.message().find("confusion_matrix"), std::string::npos) << e.what();
}

TEST(SemanticMapper, WriteLayersWritesTheThreeFilesWithTheVoxelCountsPerClass) {
  const TempDir dir("semantic_layers");
  Fixture f;
  f.mapper.AddImage(Image(0));
  f.mapper.AddKeyframeData(Keyframe(0));
  f.mapper.AddImage(Image(kStep));
  f.mapper.AddKeyframeData(Keyframe(1));
  f.mapper.UpdatePoses(
      {Pose(0, core::SE3(), 0), Pose(1, Yaw90(Eigen::Vector3d(20.0, 0.0, 0.0)), 0)});
  LayerContext ctx;
  ctx.out_dir = dir.path();
  const LayerOutput out = f.mapper.WriteLayers(ctx);  // flushes the waiting keyframe
  EXPECT_EQ(out.mapper, "semantic");
  for (const char* name :
       {"semantic_voxels.ply", "semantic_classes.csv", "semantic_fuel_density.png"}) {
    EXPECT_TRUE(std::filesystem::exists(dir.File(name))) << name;
    EXPECT_GT(std::filesystem::file_size(dir.File(name)), 0u) << name;
  }
  const std::string csv = test::Slurp(dir.File("semantic_classes.csv"));
  std::map<std::string, std::string> voxels_by_class;
  std::istringstream lines(csv);
  std::string line;
  std::getline(lines, line);
  EXPECT_EQ(line, "id,name,voxels,area_m2,volume_m3");
  while (std::getline(lines, line)) {
    const auto c1 = line.find(','), c2 = line.find(',', c1 + 1), c3 = line.find(',', c2 + 1);
    voxels_by_class[line.substr(c1 + 1, c2 - c1 - 1)] = line.substr(c2 + 1, c3 - c2 - 1);
  }
  ASSERT_EQ(voxels_by_class.size(), 12u) << csv;
  EXPECT_EQ(voxels_by_class["fuel"], std::to_string(kPlanePoints)) << csv;
  EXPECT_EQ(voxels_by_class["ground"], std::to_string(kPlanePoints)) << csv;
  for (const auto& [name, count] : voxels_by_class) {
    if (name != "fuel" && name != "ground") {
      EXPECT_EQ(count, "0") << name;
    }
  }
  // Fuel figures: 2 x 1320 voxels of 0.1 m; the plane is vertical, so a footprint of
  // 2 x 30 columns.
  double fuel_voxels = -1, keyframes = -1;
  for (const auto& fig : out.figures) {
    if (fig.key == "fuel_voxels") fuel_voxels = fig.value;
    if (fig.key == "keyframes") keyframes = fig.value;
  }
  EXPECT_EQ(fuel_voxels, static_cast<double>(kPlanePoints));
  EXPECT_EQ(keyframes, 2.0);
  EXPECT_NE(csv.find("8,fuel,2640,0.600,2.6400"), std::string::npos) << csv;
  EXPECT_EQ(Warnings(*f.log), 0u);
}

TEST(SemanticMapper, AGeoreferencedRunWritesTheGeoTiffAndTheVoxelsInTheGeoFrame) {
  const TempDir plain("semantic_plain"), geo("semantic_geo");
  Fixture f;
  f.mapper.AddImage(Image(0));
  f.mapper.AddKeyframeData(Keyframe(0));
  f.mapper.UpdatePoses({Pose(0, core::SE3(), 0)});
  LayerContext ctx;
  ctx.out_dir = plain.path();
  f.mapper.WriteLayers(ctx);
  EXPECT_FALSE(std::filesystem::exists(plain.File("semantic_fuel_density.tif")));
  ctx.out_dir = geo.path();
  ctx.geo_origin = core::Geodetic{47.0, 8.0, 450.0};
  ctx.T_geo_world = core::SE3(Eigen::Quaterniond::Identity(), Eigen::Vector3d(100.0, -50.0, 2.0));
  const LayerOutput out = f.mapper.WriteLayers(ctx);
  const std::string tif = test::Slurp(geo.File("semantic_fuel_density.tif"));
  ASSERT_GT(tif.size(), 8u);
  EXPECT_EQ(tif.substr(0, 4), std::string("II*\0", 4));  // a little-endian TIFF
  EXPECT_NE(std::find(out.files.begin(), out.files.end(), geo.File("semantic_fuel_density.tif")),
            out.files.end());
  const io::LabeledCloud a = io::ReadLabeledPly(plain.File("semantic_voxels.ply"));
  const io::LabeledCloud b = io::ReadLabeledPly(geo.File("semantic_voxels.ply"));
  ASSERT_EQ(a.points.size(), b.points.size());
  ASSERT_FALSE(a.points.empty());
  for (std::size_t i = 0; i < a.points.size(); ++i)
    EXPECT_LT((b.points[i] - (a.points[i] + Eigen::Vector3d(100.0, -50.0, 2.0))).norm(), 1e-3);
  EXPECT_EQ(a.classes, b.classes);
}

}  // namespace
}  // namespace fieldslam::mappers::semantic
