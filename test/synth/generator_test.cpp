// Synthetic dataset writer and the embedded data/synthetic set.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>

#include "kdes/geometry/back_projection.h"
#include "kdes/frames/dataset.h"
#include "kdes/synth/generator.h"
#include "test_utils.h"

namespace fs = std::filesystem;

namespace {

// The options data/synthetic was generated with (data/synthetic/README.md):
//   kdes_synth data/synthetic --seed 2011 --frames-per-revolution 5
//       --categories sphere box cylinder cone torus mug --force
kdes::synth::GeneratorOptions embeddedOptions() {
  kdes::synth::GeneratorOptions o;
  o.seed = 2011;
  o.frames_per_revolution = 5;
  o.categories = {"sphere", "box", "cylinder", "cone", "torus", "mug"};
  return o;
}

fs::path embeddedDir() { return kdes::test::sourceDir() / "data" / "synthetic"; }

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

// Relative path -> bytes of every regular file under root except README.md.
std::map<std::string, std::string> tree(const fs::path& root) {
  std::map<std::string, std::string> out;
  for (const auto& e : fs::recursive_directory_iterator(root))
    if (e.is_regular_file() && e.path().filename() != "README.md")
      out[fs::relative(e.path(), root).string()] = slurp(e.path());
  return out;
}

// Elevation of the camera above the table: the angle between the optical axis and the
// plane fitted (least squares) to the back-projected table pixels (outside the mask).
double tableElevationDeg(const kdes::frames::RGBDFrame& f) {
  pcl::PointCloud<pcl::PointXYZRGB> cloud;
  kdes::geometry::backProject(f, kdes::geometry::Intrinsics(), cloud);
  std::vector<Eigen::Vector3d> pts;
  for (int r = 0; r < f.height(); ++r)
    for (int c = 0; c < f.width(); ++c) {
      const auto& p = cloud.at(c, r);
      if (std::isfinite(p.z) && f.mask.at<std::uint8_t>(r, c) == 0) pts.emplace_back(p.x, p.y, p.z);
    }
  if (pts.size() < 50) return -1;
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const auto& p : pts) mean += p;
  mean /= double(pts.size());
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (const auto& p : pts) cov += (p - mean) * (p - mean).transpose();
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(cov);
  const Eigen::Vector3d n = es.eigenvectors().col(0);  // smallest eigenvalue
  return std::asin(std::abs(n.z())) * 180.0 / 3.14159265358979323846;
}

}  // namespace

TEST(SynthData, RegeneratingTheEmbeddedSetGivesIdenticalFiles) {
  KDES_REQUIRE_PATH(embeddedDir());
  kdes::test::TempDir tmp("kdes_synth");
  const auto report = kdes::synth::writeDataset(tmp.str(), embeddedOptions());
  const auto ours = tree(tmp.path()), theirs = tree(embeddedDir());
  EXPECT_EQ(report.frames, 6u * 3 * 3 * 5);
  EXPECT_EQ(report.files, ours.size());
  ASSERT_EQ(ours.size(), theirs.size());
  std::size_t differing = 0;
  for (const auto& [name, bytes] : theirs) {
    const auto it = ours.find(name);
    ASSERT_NE(it, ours.end()) << name << " is in data/synthetic but was not regenerated";
    if (it->second != bytes) {
      ++differing;
      ADD_FAILURE() << name << " differs from its regenerated copy";
      if (differing > 5) break;
    }
  }
}

TEST(SynthData, LoaderReadsEveryEmbeddedFrameWithItsLocation) {
  KDES_REQUIRE_PATH(embeddedDir());
  const auto ds = kdes::frames::Dataset::scan(embeddedDir().string());
  EXPECT_TRUE(ds.malformed().empty());
  ASSERT_EQ(ds.size(), 270u);
  EXPECT_EQ(ds.categories().size(), 6u);
  EXPECT_EQ(ds.instances().size(), 18u);
  std::map<int, int> per_video;
  for (std::size_t i = 0; i < ds.size(); ++i) {
    const auto f = ds.load(i);
    const std::string name = f.id.name();
    per_video[f.id.video]++;
    EXPECT_TRUE(f.has_location) << name;
    EXPECT_TRUE(f.warnings.empty()) << name;
    EXPECT_TRUE(f.hasColor()) << name;
    EXPECT_GE(f.top_left.x, 0) << name;
    EXPECT_GE(f.top_left.y, 0) << name;
    EXPECT_LE(f.top_left.x + f.width(), 640) << name;
    EXPECT_LE(f.top_left.y + f.height(), 480) << name;
    EXPECT_GE(std::min(f.width(), f.height()), 40) << name;
    EXPECT_LE(std::max(f.width(), f.height()), 200) << name;
    const int object = cv::countNonZero(f.mask);
    const int valid = cv::countNonZero(f.depth);
    const int table = cv::countNonZero((f.depth != 0) & (f.mask == 0));
    EXPECT_GT(object, 500) << name;
    EXPECT_GT(table, 100) << name << ": the crop should show some table";
    EXPECT_GT(valid, 0.7 * f.depth.total()) << name;
    EXPECT_LT(valid, f.depth.total()) << name << ": Kinect-like depth has missing readings";
  }
  EXPECT_EQ(per_video[1], 90);
  EXPECT_EQ(per_video[2], 90);
  EXPECT_EQ(per_video[4], 90);
}

// A frame written by writeDataset and read back by frames::loadFrame equals the in-memory
// render (colour, depth, mask, crop position): the file formats and the loc convention
// agree with the loader.
TEST(SynthData, WrittenFrameReadsBackAsTheInMemoryRender) {
  kdes::test::TempDir tmp("kdes_synth");
  auto o = embeddedOptions();
  o.categories = {"mug", "torus"};
  o.instances_per_category = 2;
  o.frames_per_revolution = 3;
  kdes::synth::writeDataset(tmp.str(), o);
  const auto objects = kdes::synth::selectedObjects(o);
  const auto all = kdes::synth::defaultCatalogue(o.seed, o.instances_per_category);
  ASSERT_EQ(objects.size(), 4u);
  std::size_t k = 0;
  while (k < objects.size() && objects[k].instanceName() != "mug_2") ++k;
  ASSERT_LT(k, objects.size());
  const auto& spec = objects[k];
  std::size_t catalogue_index = 0;
  while (all[catalogue_index].instanceName() != spec.instanceName()) ++catalogue_index;
  const int frame = 2;
  const std::size_t video_index = 1;  // video 2, 45 deg
  kdes::synth::CameraPose pose{o.distance_m, 45.0, kdes::synth::turntableAngle(frame, 3, video_index)};
  const auto mem = kdes::synth::renderFrame(spec, pose, kdes::synth::frameNoiseSeed(o.seed, catalogue_index, 2, frame));
  const fs::path dir = tmp.path() / spec.category / spec.instanceName();
  const auto disk = kdes::frames::loadFrame(kdes::frames::FramePaths::forCrop(dir.string(), spec.instanceName() + "_2_2"));
  EXPECT_EQ(disk.id.category, "mug");
  EXPECT_EQ(disk.id.instance, spec.instance);
  EXPECT_EQ(disk.id.video, 2);
  EXPECT_EQ(disk.id.frame, 2);
  EXPECT_EQ(disk.top_left, mem.top_left);
  ASSERT_EQ(disk.depth.size(), mem.depth.size());
  EXPECT_EQ(cv::countNonZero(disk.depth != mem.depth), 0);
  EXPECT_EQ(cv::countNonZero(disk.mask != mem.mask), 0);
  EXPECT_EQ(cv::norm(disk.color, mem.color, cv::NORM_INF), 0);
  // The loc file holds the 1-based top-left.
  EXPECT_EQ(slurp(dir / (spec.instanceName() + "_2_2_loc.txt")),
            std::to_string(mem.top_left.x + 1) + "," + std::to_string(mem.top_left.y + 1) + "\n");
  // The mask file is a 1-bit PNG holding 0/1, like the dataset's (IHDR bit depth = 1).
  const std::string png = slurp(dir / (spec.instanceName() + "_2_2_maskcrop.png"));
  ASSERT_GT(png.size(), 26u);
  EXPECT_EQ(static_cast<int>(static_cast<unsigned char>(png[24])), 1);
}

// Video 4 is filmed from higher up than video 2, and video 2 than video 1: measurable
// from the table plane in the embedded data (nominal 30, 45, 60 deg).
TEST(SynthData, TablePlaneShowsTheVideoElevations) {
  KDES_REQUIRE_PATH(embeddedDir());
  const auto ds = kdes::frames::Dataset::scan(embeddedDir().string());
  std::map<int, std::vector<double>> est;
  for (std::size_t i = 0; i < ds.size(); ++i) {
    const auto f = ds.load(i);
    if (f.id.category != "box" && f.id.category != "sphere") continue;
    const double e = tableElevationDeg(f);
    if (e >= 0) est[f.id.video].push_back(e);
  }
  const auto median = [](std::vector<double> v) {
    std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
    return v[v.size() / 2];
  };
  ASSERT_EQ(est.size(), 3u);
  const double e1 = median(est[1]), e2 = median(est[2]), e4 = median(est[4]);
  std::cout << "table-plane elevation (median): video 1 " << e1 << ", video 2 " << e2 << ", video 4 " << e4
            << " deg\n";
  EXPECT_NEAR(e1, 30, 2.0);
  EXPECT_NEAR(e2, 45, 2.0);
  EXPECT_NEAR(e4, 60, 2.0);
  EXPECT_LT(e1, e2);
  EXPECT_LT(e2, e4);
}

TEST(SynthData, DifferentSeedsGiveDifferentNoiseSameSeedSameFiles) {
  kdes::test::TempDir a("kdes_synth"), b("kdes_synth"), c("kdes_synth");
  auto o = embeddedOptions();
  o.categories = {"cone"};
  o.instances_per_category = 1;
  o.frames_per_revolution = 2;
  kdes::synth::writeDataset(a.str(), o);
  kdes::synth::writeDataset(b.str(), o);
  o.seed = 2012;
  kdes::synth::writeDataset(c.str(), o);
  const auto ta = tree(a.path()), tb = tree(b.path()), tc = tree(c.path());
  EXPECT_EQ(ta, tb);
  ASSERT_EQ(ta.size(), tc.size());
  int depth_differs = 0;
  for (const auto& [name, bytes] : ta)
    if (name.find("_depthcrop.png") != std::string::npos && tc.at(name) != bytes) ++depth_differs;
  EXPECT_EQ(depth_differs, 6);  // every depth file (3 videos x 2 frames)
}

TEST(SynthData, RefusesToOverwriteWithoutForceAndLeavesNoTemporaries) {
  kdes::test::TempDir tmp("kdes_synth");
  auto o = embeddedOptions();
  o.categories = {"sphere"};
  o.instances_per_category = 1;
  o.frames_per_revolution = 1;
  kdes::synth::writeDataset(tmp.str(), o);
  // A leftover of an interrupted run is cleaned up; no temporary survives a run.
  const fs::path stale = tmp.path() / "sphere" / "sphere_1" / "sphere_1_1_1_crop.png.tmp";
  std::ofstream(stale) << "half";
  try {
    kdes::synth::writeDataset(tmp.str(), o);
    FAIL() << "expected a refusal";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("already exists"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("sphere_1_1_1_depthcrop.png"), std::string::npos) << e.what();
  }
  o.overwrite = true;
  const auto r = kdes::synth::writeDataset(tmp.str(), o);
  EXPECT_EQ(r.frames, 3u);
  for (const auto& e : fs::recursive_directory_iterator(tmp.path()))
    EXPECT_NE(e.path().extension(), ".tmp") << e.path();
}

TEST(SynthData, BadOptionsAreClearErrors) {
  kdes::test::TempDir tmp("kdes_synth");
  auto o = embeddedOptions();
  o.categories = {"teapot"};
  try {
    kdes::synth::writeDataset(tmp.str(), o);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("teapot"), std::string::npos) << e.what();
  }
  o = embeddedOptions();
  o.frames_per_revolution = 0;
  EXPECT_THROW(kdes::synth::writeDataset(tmp.str(), o), std::invalid_argument);
  EXPECT_THROW(kdes::synth::defaultCatalogue(1, 0), std::invalid_argument);
  const fs::path file = tmp.path() / "plain_file";
  std::ofstream(file) << "x";
  try {
    kdes::synth::writeDataset(file.string(), embeddedOptions());
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("plain_file"), std::string::npos) << e.what();
  }
}

// Instances of a category differ in size (so instance recognition is possible); the
// catalogue covers at least 6 shapes with >= 3 instances each.
TEST(SynthData, CatalogueInstancesDifferInSizeAndColour) {
  const auto cat = kdes::synth::defaultCatalogue(2011, 3);
  std::map<std::string, std::vector<kdes::synth::ObjectSpec>> by;
  for (const auto& s : cat) by[s.category].push_back(s);
  EXPECT_GE(by.size(), 6u);
  for (const auto& [name, list] : by) {
    ASSERT_EQ(list.size(), 3u) << name;
    for (std::size_t i = 0; i < list.size(); ++i)
      for (std::size_t j = i + 1; j < list.size(); ++j) {
        const double bi = list[i].boundingRadius(), bj = list[j].boundingRadius();
        const double hi = list[i].objectHeight(), hj = list[j].objectHeight();
        EXPECT_GT(std::max(std::abs(bi - bj) / std::max(bi, bj), std::abs(hi - hj) / std::max(hi, hj)), 0.08)
            << list[i].instanceName() << " vs " << list[j].instanceName();
        double dc = 0;
        for (int k = 0; k < 3; ++k) dc += std::abs(list[i].colour_rgb[k] - list[j].colour_rgb[k]);
        EXPECT_GT(dc, 0.3) << list[i].instanceName() << " vs " << list[j].instanceName();
      }
  }
  // The seed only jitters: another seed, the same shapes within a few percent.
  const auto other = kdes::synth::defaultCatalogue(7, 3);
  for (std::size_t i = 0; i < cat.size(); ++i) {
    EXPECT_EQ(cat[i].shape, other[i].shape);
    EXPECT_NEAR(cat[i].boundingRadius() / other[i].boundingRadius(), 1.0, 0.1);
  }
}

// The embedded set is usable for both tasks: with a few crude depth-only shape features
// (no colour), 1-nearest-neighbour category recognition on an unseen instance (leave one
// instance out) is far above chance (1/6); with size + mean colour, instance recognition
// on the unseen video 2 (train on videos 1 and 4) is almost perfect.
TEST(SynthData, CategoriesSeparableFromDepthInstancesFromSizeAndColour) {
  KDES_REQUIRE_PATH(embeddedDir());
  const auto ds = kdes::frames::Dataset::scan(embeddedDir().string());
  struct Item {
    std::string category, instance;
    int video;
    std::vector<double> shape, size_colour;
  };
  std::vector<Item> items;
  for (std::size_t i = 0; i < ds.size(); ++i) {
    const auto f = ds.load(i);
    pcl::PointCloud<pcl::PointXYZRGB> cloud;
    kdes::geometry::backProject(f, kdes::geometry::Intrinsics(), cloud);
    std::vector<Eigen::Vector3d> pts;
    cv::Mat obj = f.mask != 0;
    for (int r = 0; r < f.height(); ++r)
      for (int c = 0; c < f.width(); ++c) {
        const auto& p = cloud.at(c, r);
        if (obj.at<std::uint8_t>(r, c) && std::isfinite(p.z)) pts.emplace_back(p.x, p.y, p.z);
      }
    Eigen::Vector3d mean = Eigen::Vector3d::Zero();
    for (const auto& p : pts) mean += p;
    mean /= double(pts.size());
    Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
    for (const auto& p : pts) cov += (p - mean) * (p - mean).transpose();
    cov /= double(pts.size());
    const Eigen::Vector3d ev = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(cov).eigenvalues().cwiseMax(0).cwiseSqrt();
    int x0 = f.width(), x1 = -1, y0 = f.height(), y1 = -1;
    for (int r = 0; r < f.height(); ++r)
      for (int c = 0; c < f.width(); ++c)
        if (obj.at<std::uint8_t>(r, c)) x0 = std::min(x0, c), x1 = std::max(x1, c), y0 = std::min(y0, r), y1 = std::max(y1, r);
    const double bw = x1 - x0 + 1, bh = y1 - y0 + 1;
    const double fill = cv::countNonZero(obj) / (bw * bh);
    // Fill of the top and bottom thirds of the silhouette (cone: narrow top; mug: handle).
    auto bandFill = [&](int r0, int r1) {
      int n = 0;
      for (int r = r0; r < r1; ++r)
        for (int c = x0; c <= x1; ++c) n += obj.at<std::uint8_t>(r, c) != 0;
      return n / (bw * std::max(1, r1 - r0));
    };
    const int third = static_cast<int>(bh / 3);
    // Horizontal depth curvature: median |z(c-6) + z(c+6) - 2 z(c)| (mm) over object pixels
    // (0 on a box face, (12 px * pixel size)^2 / R on a cylinder of radius R).
    std::vector<double> curv;
    int missing = 0;
    for (int r = 0; r < f.height(); ++r)
      for (int c = 0; c < f.width(); ++c) {
        if (!obj.at<std::uint8_t>(r, c)) continue;
        const int z = f.depth.at<std::uint16_t>(r, c);
        missing += z == 0;
        if (c < 6 || c + 6 >= f.width() || !z) continue;
        const int zl = f.depth.at<std::uint16_t>(r, c - 6), zr = f.depth.at<std::uint16_t>(r, c + 6);
        if (!zl || !zr || !obj.at<std::uint8_t>(r, c - 6) || !obj.at<std::uint8_t>(r, c + 6)) continue;
        curv.push_back(std::abs(zl + zr - 2.0 * z));
      }
    std::nth_element(curv.begin(), curv.begin() + curv.size() / 2, curv.end());
    const double curvature = curv.empty() ? 0 : curv[curv.size() / 2];
    const double hole_fraction = double(missing) / cv::countNonZero(obj);
    Item it;
    it.category = f.id.category;
    it.instance = f.id.instanceName();
    it.video = f.id.video;
    it.shape = {ev[1] / ev[2], ev[0] / ev[2], fill, bh / bw, bandFill(y0, y0 + third), bandFill(y1 + 1 - third, y1 + 1),
                curvature / 3.0, 10 * hole_fraction};
    const cv::Scalar mc = cv::mean(f.color, obj);
    it.size_colour = {ev[0] * 20, ev[1] * 20, ev[2] * 20, mc[0] / 255, mc[1] / 255, mc[2] / 255};
    items.push_back(it);
  }
  // Each shape feature standardised over the set (z-scores), so none dominates.
  for (std::size_t k = 0; k < items[0].shape.size(); ++k) {
    double m = 0, m2 = 0;
    for (const auto& it : items) m += it.shape[k], m2 += it.shape[k] * it.shape[k];
    m /= double(items.size());
    const double sd = std::sqrt(std::max(1e-12, m2 / double(items.size()) - m * m));
    for (auto& it : items) it.shape[k] = (it.shape[k] - m) / sd;
  }
  auto nearest = [&](const Item& q, bool shape, auto&& usable) {
    double best = 1e300;
    const Item* arg = nullptr;
    for (const auto& t : items) {
      if (!usable(t)) continue;
      const auto& a = shape ? q.shape : q.size_colour;
      const auto& b = shape ? t.shape : t.size_colour;
      double d = 0;
      for (std::size_t k = 0; k < a.size(); ++k) d += (a[k] - b[k]) * (a[k] - b[k]);
      if (d < best) best = d, arg = &t;
    }
    return arg;
  };
  int cat_ok = 0, inst_ok = 0, inst_n = 0;
  std::map<std::string, std::map<std::string, int>> confusion;
  for (const auto& q : items) {
    const auto* nn = nearest(q, true, [&](const Item& t) { return t.instance != q.instance; });
    cat_ok += nn->category == q.category;
    confusion[q.category][nn->category]++;
    if (q.video == 2) {
      ++inst_n;
      inst_ok += nearest(q, false, [&](const Item& t) { return t.video != 2; })->instance == q.instance;
    }
  }
  const double cat_acc = double(cat_ok) / items.size(), inst_acc = double(inst_ok) / inst_n;
  std::cout << "1-NN category accuracy (depth shape, leave-instance-out) " << cat_acc
            << ", instance accuracy (size + colour, test video 2) " << inst_acc << "\n";
  for (const auto& [truth, row] : confusion) {
    std::cout << "  " << truth << ":";
    for (const auto& [pred, n] : row) std::cout << " " << pred << "=" << n;
    std::cout << "\n";
  }
  EXPECT_GT(cat_acc, 0.6);
  EXPECT_GT(inst_acc, 0.9);
}
