// Archive format versions: version 2 (written) hashes with XXH3-64, version 1 (FNV-1a 64)
// stays readable. test/data/format/v1/ holds a feature store, its codebooks and a model
// written by a version-1 build (README.md there says how); they must load, verify and
// predict as that build did.
#include <H5Cpp.h>
#include <gtest/gtest.h>
#include <xxhash.h>

#include <cstring>
#include <fstream>
#include <nlohmann/json.hpp>

#include <Eigen/Core>

#include "kdes/io/archive_reader.h"
#include "kdes/io/model_archive.h"
#include "kdes/frames/rgbd_frame.h"
#include "kdes/pipeline/feature_store.h"
#include "kdes/pipeline/recognizer.h"
#include "test_utils.h"

namespace fs = std::filesystem;
using kdes::io::ArchiveReader;
using kdes::io::ModelArchive;
using kdes::io::ModelFileError;

namespace {

fs::path v1() { return kdes::test::sourceDir() / "test/data/format/v1"; }

std::uint64_t fnv(const std::string& bytes) {
  std::uint64_t h = 0xcbf29ce484222325ULL;
  for (unsigned char b : bytes) h = (h ^ b) * 0x100000001b3ULL;
  return h;
}
std::string u64(std::uint64_t v) { return std::string(reinterpret_cast<const char*>(&v), sizeof v); }

int rootVersion(const fs::path& p) {
  H5::H5File f(p.string(), H5F_ACC_RDONLY);
  std::int32_t v = 0;
  f.openGroup("/").openAttribute("format_version").read(H5::PredType::NATIVE_INT32, &v);
  return v;
}

}  // namespace

TEST(ArchiveFormat, EntryChecksumIsTheHashOfTheDocumentedBytes) {
  // docs/model_file.md: name, 0, kind, 0, dims as uint64 LE, payload -- one byte string.
  ModelArchive::Entry e;
  e.kind = ModelArchive::EntryKind::MatrixF32;
  e.shape = {2, 3};
  e.f32 = {1.5f, -2.f, 0.f, 3.25f, 1e-7f, -0.f};
  std::string bytes = std::string("features/spin") + '\0' + "matrix_f32" + '\0' + u64(2) + u64(3);
  bytes.append(reinterpret_cast<const char*>(e.f32.data()), e.f32.size() * sizeof(float));
  EXPECT_EQ(ModelArchive::entryChecksum("features/spin", e, 2), XXH3_64bits(bytes.data(), bytes.size()));
  EXPECT_EQ(ModelArchive::entryChecksum("features/spin", e, 1), fnv(bytes));
  EXPECT_EQ(ModelArchive::entryChecksum("features/spin", e), ModelArchive::entryChecksum("features/spin", e, 2));
  ModelArchive::Entry t;
  t.kind = ModelArchive::EntryKind::Json;
  t.text = "{\"a\":1}";
  const std::string tb = std::string("config") + '\0' + "json" + '\0' + t.text;
  EXPECT_EQ(ModelArchive::entryChecksum("config", t, 2), XXH3_64bits(tb.data(), tb.size()));
  EXPECT_STREQ(ModelArchive::checksumAttribute(1), "fnv1a64");
  EXPECT_STREQ(ModelArchive::checksumAttribute(2), "xxh3_64");
  EXPECT_THROW(ModelArchive::checksumAttribute(3), std::invalid_argument);
}

TEST(ArchiveFormat, SavedFilesAreVersion2WithXxh3Checksums) {
  kdes::test::TempDir tmp("format_v2");
  ModelArchive a;
  a.putString("notes", "x");
  a.putInts("labels", {1, 2, 3});
  const fs::path p = tmp.path() / "a.h5";
  a.save(p.string());
  EXPECT_EQ(rootVersion(p), 2);
  H5::H5File f(p.string(), H5F_ACC_RDONLY);
  const H5::DataSet ds = f.openDataSet("labels");
  EXPECT_TRUE(ds.attrExists("xxh3_64"));
  EXPECT_FALSE(ds.attrExists("fnv1a64"));
  std::uint64_t stored = 0;
  ds.openAttribute("xxh3_64").read(H5::PredType::NATIVE_UINT64, &stored);
  ModelArchive::Entry e;
  e.kind = ModelArchive::EntryKind::VectorI32;
  e.shape = {3};
  e.i32 = {1, 2, 3};
  EXPECT_EQ(stored, ModelArchive::entryChecksum("labels", e, 2));
  // Root: "kdes-model", then per entry in sorted order: name, 0, checksum.
  std::string root = "kdes-model";
  ModelArchive::Entry n;
  n.kind = ModelArchive::EntryKind::String;
  n.text = "x";
  root += std::string("labels") + '\0' + u64(ModelArchive::entryChecksum("labels", e, 2));
  root += std::string("notes") + '\0' + u64(ModelArchive::entryChecksum("notes", n, 2));
  std::uint64_t root_sum = 0;
  f.openGroup("/").openAttribute("checksum").read(H5::PredType::NATIVE_UINT64, &root_sum);
  EXPECT_EQ(root_sum, XXH3_64bits(root.data(), root.size()));
}

TEST(ArchiveFormat, Version1FilesLoadVerifyAndPredictAsTheyDid) {
  KDES_REQUIRE_PATH(v1() / "model.h5");
  for (const char* name : {"features.h5", "codebooks.h5", "model.h5"}) {
    EXPECT_EQ(rootVersion(v1() / name), 1) << name << " is meant to be a version-1 file";
    EXPECT_EQ(ModelArchive::load((v1() / name).string()).formatVersion(), 1) << name;
    EXPECT_EQ(ArchiveReader((v1() / name).string()).formatVersion(), 1) << name;
  }
  std::ifstream in(v1() / "expected.json");
  const nlohmann::json expected = nlohmann::json::parse(in);

  const auto store = kdes::pipeline::FeatureStore::load((v1() / "features.h5").string());
  EXPECT_EQ(store.size(), expected.at("store_frames").get<std::size_t>());
  for (const auto& [d, dim] : expected.at("store_dims").items())
    EXPECT_EQ(store.features.at(d).rows(), dim.get<long>()) << d;

  const auto rec = kdes::pipeline::Recognizer::load((v1() / "model.h5").string());
  // The same model re-saved (version 2) predicts exactly as the version-1 file.
  kdes::test::TempDir tmp("format_v1_model");
  ModelArchive::load((v1() / "model.h5").string()).save((tmp.path() / "m2.h5").string());
  EXPECT_EQ(rootVersion(tmp.path() / "m2.h5"), 2);
  const auto rec2 = kdes::pipeline::Recognizer::load((tmp.path() / "m2.h5").string());
  for (const auto& p : expected.at("predictions")) {
    const auto frame = kdes::frames::loadFrame(kdes::frames::FramePaths::forCrop(
        (kdes::test::sourceDir() / p.at("dir").get<std::string>()).string(), p.at("stem").get<std::string>()));
    const auto got = rec.predict(frame);
    EXPECT_EQ(rec2.predict(frame).scores, got.scores) << p.at("stem");
    EXPECT_EQ(got.label, p.at("label").get<std::string>()) << p.at("stem");
    const auto& want = p.at("scores");
    ASSERT_EQ(got.scores.size(), want.size());
    // Against the version-1 build's own scores: 0.02, because EMK pools in double since
    // then (word kernels and G x cell means; with G's entries near 1000 the scores of these
    // 16-word codebooks moved by up to 0.009). The labels are the same.
    for (std::size_t c = 0; c < got.classes.size(); ++c)
      EXPECT_NEAR(got.scores[c], want.at(got.classes[c]).get<double>(), 0.02) << p.at("stem") << " " << got.classes[c];
  }
}

TEST(ArchiveFormat, Version1ChecksumsAreStillChecked) {
  KDES_REQUIRE_PATH(v1() / "features.h5");
  kdes::test::TempDir tmp("format_v1_bad");
  const fs::path bad = tmp.path() / "features.h5";
  fs::copy_file(v1() / "features.h5", bad);
  {  // one stored feature value changed, behind HDF5's back (raw data has no HDF5 checksum)
    H5::H5File f(bad.string(), H5F_ACC_RDWR);
    H5::Group g = f.openGroup("features");
    const std::string first = g.getObjnameByIdx(0);
    H5::DataSet ds = g.openDataSet(first);
    const hsize_t one[2] = {1, 1}, start[2] = {0, 0};
    H5::DataSpace fs_ = ds.getSpace();
    fs_.selectHyperslab(H5S_SELECT_SET, one, start);
    float v = 0;
    ds.read(&v, H5::PredType::NATIVE_FLOAT, H5::DataSpace(2, one), fs_);
    v += 1.f;
    ds.write(&v, H5::PredType::NATIVE_FLOAT, H5::DataSpace(2, one), fs_);
  }
  try {
    ModelArchive::load(bad.string());
    FAIL() << "a changed value of a version-1 file was not detected";
  } catch (const ModelFileError& e) {
    EXPECT_EQ(e.kind(), ModelFileError::Kind::ChecksumMismatch) << e.what();
  }
}

TEST(ArchiveFormat, Version1LoadedAndSavedBecomesVersion2WithTheSameEntries) {
  KDES_REQUIRE_PATH(v1() / "codebooks.h5");
  kdes::test::TempDir tmp("format_resave");
  const ModelArchive old = ModelArchive::load((v1() / "codebooks.h5").string());
  const fs::path p = tmp.path() / "codebooks.h5";
  old.save(p.string());
  EXPECT_EQ(rootVersion(p), 2);
  const ModelArchive again = ModelArchive::load(p.string());
  EXPECT_EQ(again.formatVersion(), 2);
  ASSERT_EQ(again.names(), old.names());
  using EK = ModelArchive::EntryKind;
  for (const auto& n : old.names()) {
    ASSERT_EQ(again.kind(n), old.kind(n)) << n;
    switch (old.kind(n)) {
      case EK::MatrixF32:
        EXPECT_EQ(again.getMatrix<Eigen::MatrixXf>(n), old.getMatrix<Eigen::MatrixXf>(n)) << n;
        break;
      case EK::MatrixF64:
        EXPECT_EQ(again.getMatrix<Eigen::MatrixXd>(n), old.getMatrix<Eigen::MatrixXd>(n)) << n;
        break;
      case EK::VectorI32:
        EXPECT_EQ(again.getInts(n), old.getInts(n)) << n;
        break;
      default:
        EXPECT_EQ(again.getString(n), old.getString(n)) << n;
    }
  }
}
