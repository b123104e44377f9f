// Archive format versions: version 2 (written) hashes with XXH3-64, version 1 (FNV-1a 64)
// stays readable. test/data/format/v1/ and v2/ each hold a feature store, its codebooks and
// a model written by a build of that version (README.md there says how); they must load,
// verify and predict as that build did, and a version-2 file re-saved by this build is the
// same file.
#include <H5Cpp.h>
#include <gtest/gtest.h>
#include <xxhash.h>

#include <cstring>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>

#include <Eigen/Core>

#include "kdes/io/archive_reader.h"
#include "kdes/io/model_archive.h"
#include "kdes/frames/rgbd_frame.h"
#include "kdes/pipeline/feature_store.h"
#include "kdes/pipeline/recognizer.h"
#include "kdes/version.h"
#include "test_utils.h"

namespace fs = std::filesystem;
using kdes::io::ArchiveReader;
using kdes::io::ModelArchive;
using kdes::io::ModelFileError;

namespace {

fs::path v1() { return kdes::test::sourceDir() / "test/data/format/v1"; }
fs::path v2() { return kdes::test::sourceDir() / "test/data/format/v2"; }
const char* const kFiles[] = {"features.h5", "codebooks.h5", "model.h5"};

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
std::uint64_t rootChecksum(const fs::path& p) {
  H5::H5File f(p.string(), H5F_ACC_RDONLY);
  std::uint64_t v = 0;
  f.openGroup("/").openAttribute("checksum").read(H5::PredType::NATIVE_UINT64, &v);
  return v;
}
std::string rootWriter(const fs::path& p) {
  H5::H5File f(p.string(), H5F_ACC_RDONLY);
  const H5::Attribute a = f.openGroup("/").openAttribute("writer");
  std::string s;
  a.read(a.getStrType(), s);
  return s.substr(0, s.find('\0'));
}
nlohmann::json expected(const fs::path& dir) {
  std::ifstream in(dir / "expected.json");
  return nlohmann::json::parse(in);
}

/// The files of `dir` are of format `version`, load (whole and entry by entry), and hold
/// the store and model of expected.json: the store's shape, and the model's predictions
/// of its three frames (labels exactly, scores within `score_tolerance`), also after the
/// model is re-saved by this build.
void expectLoadsAndPredicts(const fs::path& dir, int version, double score_tolerance) {
  const nlohmann::json want = expected(dir);
  for (const char* name : kFiles) {
    EXPECT_EQ(rootVersion(dir / name), version) << name << " is meant to be a version-" << version << " file";
    EXPECT_EQ(ModelArchive::load((dir / name).string()).formatVersion(), version) << name;
    EXPECT_EQ(ArchiveReader((dir / name).string()).formatVersion(), version) << name;
    if (want.contains("entries")) {
      EXPECT_EQ(ModelArchive::load((dir / name).string()).size(), want.at("entries").at(name).get<std::size_t>()) << name;
    }
  }
  const auto store = kdes::pipeline::FeatureStore::load((dir / "features.h5").string());
  EXPECT_EQ(store.size(), want.at("store_frames").get<std::size_t>());
  for (const auto& [d, dim] : want.at("store_dims").items())
    EXPECT_EQ(store.features.at(d).rows(), dim.get<long>()) << d;

  const auto rec = kdes::pipeline::Recognizer::load((dir / "model.h5").string());
  // The same model re-saved (version 2) predicts exactly as the file.
  kdes::test::TempDir tmp("format_model");
  ModelArchive::load((dir / "model.h5").string()).save((tmp.path() / "m2.h5").string());
  EXPECT_EQ(rootVersion(tmp.path() / "m2.h5"), 2);
  const auto rec2 = kdes::pipeline::Recognizer::load((tmp.path() / "m2.h5").string());
  for (const auto& p : want.at("predictions")) {
    const auto frame = kdes::frames::loadFrame(kdes::frames::FramePaths::forCrop(
        (kdes::test::sourceDir() / p.at("dir").get<std::string>()).string(), p.at("stem").get<std::string>()));
    const auto got = rec.predict(frame);
    EXPECT_EQ(rec2.predict(frame).scores, got.scores) << p.at("stem");
    EXPECT_EQ(got.label, p.at("label").get<std::string>()) << p.at("stem");
    const auto& scores = p.at("scores");
    ASSERT_EQ(got.scores.size(), scores.size());
    for (std::size_t c = 0; c < got.classes.size(); ++c)
      EXPECT_NEAR(got.scores[c], scores.at(got.classes[c]).get<double>(), score_tolerance)
          << p.at("stem") << " " << got.classes[c];
  }
}

/// One stored feature value of `dir`'s features.h5 changed behind HDF5's back (raw data
/// has no HDF5 checksum): loading the copy is a ChecksumMismatch.
void expectChangedValueIsDetected(const fs::path& dir) {
  kdes::test::TempDir tmp("format_bad");
  const fs::path bad = tmp.path() / "features.h5";
  fs::copy_file(dir / "features.h5", bad);
  {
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
    FAIL() << "a changed value of " << (dir / "features.h5") << " was not detected";
  } catch (const ModelFileError& e) {
    EXPECT_EQ(e.kind(), ModelFileError::Kind::ChecksumMismatch) << e.what();
  }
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
  // Scores against the version-1 build's own: 0.02, because EMK pools in double since
  // then (word kernels and G x cell means; with G's entries near 1000 the scores of these
  // 16-word codebooks moved by up to 0.009). The labels are the same.
  expectLoadsAndPredicts(v1(), 1, 0.02);
}

TEST(ArchiveFormat, Version2FilesLoadVerifyAndPredictAsTheyDid) {
  KDES_REQUIRE_PATH(v2() / "model.h5");
  // Written by the current pipeline: a score that moves by more than this is a change of
  // the maths (say so here, as for version 1), not of the file format.
  expectLoadsAndPredicts(v2(), 2, 1e-9);
}

TEST(ArchiveFormat, Version1ChecksumsAreStillChecked) {
  KDES_REQUIRE_PATH(v1() / "features.h5");
  expectChangedValueIsDetected(v1());
}

TEST(ArchiveFormat, Version2ChecksumsAreChecked) {
  KDES_REQUIRE_PATH(v2() / "features.h5");
  expectChangedValueIsDetected(v2());
}

TEST(ArchiveFormat, Version2FilesResavedAreTheSameFiles) {
  // The store was streamed (ModelArchiveWriter, kdes_extract's merge), the codebooks and
  // the model saved whole (ModelArchive::save): this build writes the same entries (root
  // checksum) and, while its "writer" attribute is the one the files hold, the same bytes.
  KDES_REQUIRE_PATH(v2() / "model.h5");
  kdes::test::TempDir tmp("format_v2_resave");
  const bool same_writer = rootWriter(v2() / "model.h5") == std::string("kdes ") + KDES_VERSION_STRING;
  if (!same_writer)
    std::cout << "note: the files were written by " << rootWriter(v2() / "model.h5") << ", this is kdes "
              << KDES_VERSION_STRING << ": their bytes are not compared\n";
  for (const char* name : kFiles) {
    const fs::path again = tmp.path() / name;
    ModelArchive::load((v2() / name).string()).save(again.string());
    EXPECT_EQ(rootChecksum(again), rootChecksum(v2() / name)) << name;
    if (same_writer) {
      EXPECT_TRUE(kdes::test::readFileBytes(again) == kdes::test::readFileBytes(v2() / name))
          << name << ": re-saved " << fs::file_size(again) << " bytes, committed " << fs::file_size(v2() / name);
    }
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
