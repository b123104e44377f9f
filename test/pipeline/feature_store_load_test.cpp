// FeatureStore::load(path, descriptors) and FeatureStoreReader: a selective load equals the
// full load for the chosen descriptors (frames, failures, config, values); every matrix it
// reads is checked against its checksum; a corrupted descriptor it does not read does not
// stop it (a full load still fails); the structure and metadata are checked as before.
#include <gtest/gtest.h>

#include <Eigen/Core>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

#include "io/archive_test_utils.h"
#include "kdes/io/model_archive.h"
#include "kdes/pipeline/feature_store.h"
#include "test_utils.h"

namespace fs = std::filesystem;
using kdes::io::ModelArchive;
using kdes::io::ModelFileError;
using kdes::pipeline::FeatureStore;
using kdes::pipeline::FeatureStoreReader;
using kdes::test::modelFileError;

namespace {

constexpr float kBeta = 1.0f / 3.0f, kGamma = 2.0f / 7.0f;

// 7 frames; alpha (dim 3) varies per frame and value, beta (dim 5) and gamma (dim 4) are
// constants, so their payloads can be found in the file.
FeatureStore sampleStore() {
  FeatureStore s;
  for (int i = 0; i < 7; ++i) {
    Eigen::VectorXf a(3);
    a << static_cast<float>(i) * 0.5f, -1.0f / static_cast<float>(i + 1), static_cast<float>(i * i);
    s.add({i < 4 ? "apple" : "ball", 1 + i % 2, 1, i + 1},
          {{"alpha", a},
           {"beta", Eigen::VectorXf::Constant(5, kBeta)},
           {"gamma", Eigen::VectorXf::Constant(4, kGamma)}});
  }
  s.addFailure("apple_1_1_9", "apple_1_1_9_depthcrop.png: truncated");
  s.config = {{"descriptors", "alpha,beta,gamma"}, {"config", {{"power", 0.5}}}};
  return s;
}

void expectSameMetadata(const FeatureStore& a, const FeatureStore& b) {
  EXPECT_EQ(a.frames, b.frames);
  EXPECT_EQ(a.failed_frames, b.failed_frames);
  EXPECT_EQ(a.failure_reasons, b.failure_reasons);
  EXPECT_EQ(a.config, b.config);
}

struct FeatureStoreLoadTest : ::testing::Test {
  kdes::test::TempDir tmp{"feature_store_load"};
  fs::path path = tmp.path() / "features.h5";
  void SetUp() override { sampleStore().save(path.string()); }
};

}  // namespace

TEST_F(FeatureStoreLoadTest, SelectiveLoadEqualsTheFullLoadForTheChosenDescriptors) {
  const FeatureStore original = sampleStore();
  const FeatureStore full = FeatureStore::load(path.string());
  ASSERT_EQ(full.features.size(), 3u);
  expectSameMetadata(full, original);
  for (const auto& [name, m] : original.features) EXPECT_EQ(full.features.at(name), m) << name;
  // The file's n x dim row-major matrix is the store's dim x n matrix (column = frame).
  const ModelArchive a = ModelArchive::load(path.string());
  EXPECT_EQ(a.getMatrix<Eigen::MatrixXf>("features/alpha", 7, 3).transpose(),
            full.features.at("alpha"));

  const FeatureStore one = FeatureStore::load(path.string(), {"alpha"});
  expectSameMetadata(one, full);
  ASSERT_EQ(one.features.size(), 1u);
  EXPECT_EQ(one.features.at("alpha"), full.features.at("alpha"));
  const FeatureStore two = FeatureStore::load(path.string(), {"gamma", "alpha", "gamma"});
  expectSameMetadata(two, full);
  ASSERT_EQ(two.features.size(), 2u);
  EXPECT_EQ(two.features.at("alpha"), full.features.at("alpha"));
  EXPECT_EQ(two.features.at("gamma"), full.features.at("gamma"));
  const FeatureStore all = FeatureStore::load(path.string(), {});
  ASSERT_EQ(all.features.size(), 3u);
  for (const auto& [name, m] : full.features) EXPECT_EQ(all.features.at(name), m) << name;
}

TEST_F(FeatureStoreLoadTest, ReaderGivesMetadataAndDescriptorsBeforeReadingFeatures) {
  const FeatureStoreReader r(path.string());
  EXPECT_EQ(r.path(), path.string());
  EXPECT_EQ(r.descriptors(), (std::vector<std::string>{"alpha", "beta", "gamma"}));
  EXPECT_TRUE(r.metadata().features.empty());
  expectSameMetadata(r.metadata(), sampleStore());
  const FeatureStore b = r.load({"beta"}), g = r.load({"gamma"});  // one open file, many loads
  EXPECT_EQ(b.features.at("beta"), Eigen::MatrixXf::Constant(5, 7, kBeta));
  EXPECT_EQ(g.features.at("gamma"), Eigen::MatrixXf::Constant(4, 7, kGamma));
  EXPECT_EQ(b.features.size() + g.features.size(), 2u);
}

TEST_F(FeatureStoreLoadTest, UnknownDescriptorIsInvalidArgumentListingTheStore) {
  try {
    FeatureStore::load(path.string(), {"alpha", "spin"});
    FAIL() << "loaded an absent descriptor";
  } catch (const std::invalid_argument& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("\"spin\""), std::string::npos) << msg;
    EXPECT_NE(msg.find("alpha, beta, gamma"), std::string::npos) << msg;
    EXPECT_NE(msg.find(path.string()), std::string::npos) << msg;
  }
}

TEST_F(FeatureStoreLoadTest, FlippedByteInALoadedDescriptorIsAChecksumMismatchNamingTheFile) {
  kdes::test::flipFloatPayload(path, kBeta, 13);
  std::string msg;
  EXPECT_EQ(modelFileError([&] { FeatureStore::load(path.string(), {"beta"}); }, &msg),
            ModelFileError::Kind::ChecksumMismatch);
  EXPECT_NE(msg.find(path.string()), std::string::npos) << msg;
  EXPECT_NE(msg.find("features/beta"), std::string::npos) << msg;
}

TEST_F(FeatureStoreLoadTest, FlippedByteInAnUnloadedDescriptorStopsOnlyAFullLoad) {
  const FeatureStore before = FeatureStore::load(path.string());
  kdes::test::flipFloatPayload(path, kGamma, 13);
  const FeatureStore sel = FeatureStore::load(path.string(), {"alpha", "beta"});
  expectSameMetadata(sel, before);
  EXPECT_EQ(sel.features.at("alpha"), before.features.at("alpha"));
  EXPECT_EQ(sel.features.at("beta"), before.features.at("beta"));
  EXPECT_EQ(sel.features.count("gamma"), 0u);
  std::string msg;
  EXPECT_EQ(modelFileError([&] { FeatureStore::load(path.string()); }, &msg),
            ModelFileError::Kind::ChecksumMismatch);
  EXPECT_NE(msg.find("features/gamma"), std::string::npos) << msg;
  EXPECT_NE(msg.find(path.string()), std::string::npos) << msg;
}

TEST_F(FeatureStoreLoadTest, MetadataAndEveryDescriptorsShapeAreStillChecked) {
  // A descriptor with a row count other than the number of frames fails on opening, even
  // when it is not loaded (as the full load always did); so does a non-store archive.
  ModelArchive a = ModelArchive::load(path.string());
  a.putMatrix("features/delta", Eigen::MatrixXf::Zero(6, 2));
  const fs::path bad = tmp.path() / "bad-shape.h5";
  a.save(bad.string());
  std::string msg;
  EXPECT_EQ(modelFileError([&] { FeatureStore::load(bad.string(), {"alpha"}); }, &msg),
            ModelFileError::Kind::WrongShape);
  EXPECT_NE(msg.find("features/delta"), std::string::npos) << msg;
  a.remove("features/delta");
  a.putString("store/kind", "something-else");
  a.save(bad.string());
  EXPECT_EQ(modelFileError([&] { FeatureStore::load(bad.string(), {"alpha"}); }),
            ModelFileError::Kind::WrongFormat);
  a.putString("store/kind", "kdes-features");
  a.putInts("frames/video", {1, 2});
  a.save(bad.string());
  EXPECT_EQ(modelFileError([&] { FeatureStoreReader r(bad.string()); }),
            ModelFileError::Kind::WrongShape);
}

TEST_F(FeatureStoreLoadTest, TruncatedStoreIsAModelFileError) {
  const auto bytes = kdes::test::readFileBytes(path);
  const fs::path cut = tmp.path() / "cut.h5";
  kdes::test::writeFileBytes(
      cut,
      std::vector<char>(bytes.begin(), bytes.begin() + static_cast<long>(bytes.size() * 2 / 3)));
  std::string msg;
  EXPECT_EQ(modelFileError([&] { FeatureStore::load(cut.string(), {"alpha"}); }, &msg),
            ModelFileError::Kind::NotModelFile);
  EXPECT_NE(msg.find("cut.h5"), std::string::npos) << msg;
}

// frames/name: written with every store (for readers that want names, e.g. h5py), checked
// against the ids on loading; a store written before it existed (no frames/name) loads.
TEST(FeatureStoreFrameNames, WrittenCheckedAndOptional) {
  kdes::test::TempDir tmp;
  const FeatureStore s = sampleStore();
  const std::string path = (tmp.path() / "s.h5").string();
  s.save(path);
  ModelArchive a = ModelArchive::load(path);
  ASSERT_TRUE(a.contains("frames/name"));
  std::vector<std::string> want;
  for (const auto& f : s.frames) want.push_back(f.name());
  EXPECT_EQ(a.getStrings("frames/name"), want);
  EXPECT_EQ(want.front(), "apple_1_1_1");

  a.remove("frames/name");  // an old store
  const std::string old_path = (tmp.path() / "old.h5").string();
  a.save(old_path);
  const FeatureStore old = FeatureStore::load(old_path);
  EXPECT_EQ(old.frames, s.frames);

  std::vector<std::string> wrong = want;
  std::swap(wrong[0], wrong[1]);
  a.putStrings("frames/name", wrong);
  const std::string bad_path = (tmp.path() / "bad.h5").string();
  a.save(bad_path);
  try {
    FeatureStore::load(bad_path);
    FAIL() << "a frames/name that contradicts the ids was accepted";
  } catch (const ModelFileError& e) {
    EXPECT_NE(std::string(e.what()).find("frames/name"), std::string::npos) << e.what();
  }
}
