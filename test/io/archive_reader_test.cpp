// ArchiveReader: entries read one at a time equal ModelArchive::load's, every entry that
// is read is checked against its checksum, and the archive's structure (entry set, stored
// checksums) is checked by the root checksum without reading the payloads.
#include "kdes/io/archive_reader.h"

#include <H5Cpp.h>
#include <gtest/gtest.h>

#include <Eigen/Core>
#include <filesystem>
#include <string>
#include <vector>

#include "io/archive_test_utils.h"
#include "kdes/io/model_archive.h"
#include "test_utils.h"

namespace fs = std::filesystem;
using kdes::io::ArchiveReader;
using kdes::io::ModelArchive;
using kdes::io::ModelFileError;
using kdes::test::modelFileError;
using EK = ModelArchive::EntryKind;

namespace {

constexpr float kAValue = 1.0f / 3.0f, kBValue = 2.0f / 7.0f;

// Two float matrices of constant, distinct values (so their payloads can be found in the
// file), a double matrix, ints, strings and JSON.
ModelArchive sampleArchive() {
  ModelArchive a;
  a.putMatrix("features/a", Eigen::MatrixXf::Constant(6, 5, kAValue));
  a.putMatrix("features/b", Eigen::MatrixXf::Constant(6, 4, kBValue));
  Eigen::MatrixXf r(3, 4);
  for (int i = 0; i < r.size(); ++i) r(i) = 0.5f * static_cast<float>(i) - 2.0f;
  a.putMatrix("pooling/words", r);
  a.putMatrix("svm/weights", Eigen::MatrixXd::Random(4, 3));
  a.putInts("frames/number", {3, 1, -2, 7});
  a.putString("store/kind", "kdes-features");
  a.putJson("config", {{"gamma", 0.25}, {"levels", {1, 2, 3}}});
  a.putMatrix("empty", Eigen::MatrixXf(0, 7));
  return a;
}

std::vector<float> readMatrix(const ArchiveReader& r, const std::string& name, long rows,
                              long cols) {
  std::vector<float> out(static_cast<std::size_t>(rows * cols));
  r.readMatrix(name, out.data(), rows, cols);
  return out;
}

struct ArchiveReaderTest : ::testing::Test {
  kdes::test::TempDir tmp{"archive_reader"};
  fs::path path = tmp.path() / "m.h5";
  void SetUp() override { sampleArchive().save(path.string()); }
};

}  // namespace

TEST_F(ArchiveReaderTest, EntriesEqualThoseOfAFullLoad) {
  const ModelArchive full = ModelArchive::load(path.string());
  const ArchiveReader r(path.string());
  EXPECT_EQ(r.path(), path.string());
  ASSERT_EQ(r.names(), full.names());
  EXPECT_EQ(r.names("features/"), (std::vector<std::string>{"features/a", "features/b"}));
  EXPECT_EQ(r.info("svm/weights").kind, EK::MatrixF64);
  EXPECT_EQ(r.info("features/b").shape, (std::vector<std::uint64_t>{6, 4}));
  const ModelArchive part =
      r.read({"pooling/words", "config", "frames/number", "store/kind", "empty"});
  EXPECT_EQ(part.source(), path.string());
  EXPECT_EQ(part.names().size(), 5u);
  EXPECT_EQ(part.getMatrix<Eigen::MatrixXf>("pooling/words"),
            full.getMatrix<Eigen::MatrixXf>("pooling/words"));
  EXPECT_EQ(part.getJson("config"), full.getJson("config"));
  EXPECT_EQ(part.getInts("frames/number"), full.getInts("frames/number"));
  EXPECT_EQ(part.getString("store/kind"), "kdes-features");
  EXPECT_EQ(part.getMatrix<Eigen::MatrixXf>("empty").cols(), 7);
  const ModelArchive all = r.read(r.names());
  EXPECT_EQ(all.getMatrix<Eigen::MatrixXd>("svm/weights"),
            full.getMatrix<Eigen::MatrixXd>("svm/weights"));
  // readMatrix gives the row-major values of the file: the same as the entry's f32.
  const auto& words = full.matrixEntry("pooling/words", EK::MatrixF32, 3, 4);
  EXPECT_EQ(readMatrix(r, "pooling/words", 3, 4), words.f32);
  EXPECT_EQ(readMatrix(r, "features/a", 6, 5), std::vector<float>(30, kAValue));
  EXPECT_TRUE(readMatrix(r, "empty", 0, 7).empty());
}

TEST_F(ArchiveReaderTest, GettersCheckPresenceTypeAndShapeLikeModelArchive) {
  const ArchiveReader r(path.string());
  const ModelArchive full = ModelArchive::load(path.string());
  std::string reader_msg, archive_msg;
  std::vector<float> buf(64);
  EXPECT_EQ(modelFileError([&] { r.readMatrix("features/c", buf.data(), 1, 1); }, &reader_msg),
            ModelFileError::Kind::MissingEntry);
  EXPECT_NE(reader_msg.find("features/c"), std::string::npos) << reader_msg;
  EXPECT_EQ(modelFileError([&] { r.readMatrix("svm/weights", buf.data(), 4, 3); }, &reader_msg),
            ModelFileError::Kind::WrongType);
  EXPECT_EQ(modelFileError([&] { full.getMatrix<Eigen::MatrixXf>("svm/weights"); }, &archive_msg),
            ModelFileError::Kind::WrongType);
  EXPECT_EQ(reader_msg, archive_msg);
  EXPECT_EQ(modelFileError([&] { r.readMatrix("features/a", buf.data(), 5, 6); }, &reader_msg),
            ModelFileError::Kind::WrongShape);
  EXPECT_EQ(
      modelFileError([&] { full.getMatrix<Eigen::MatrixXf>("features/a", 5, 6); }, &archive_msg),
      ModelFileError::Kind::WrongShape);
  EXPECT_EQ(reader_msg, archive_msg);
  EXPECT_NE(reader_msg.find("has shape 6 x 5, expected 5 x 6"), std::string::npos) << reader_msg;
  EXPECT_THROW(r.readMatrix("features/a", buf.data(), -1, 6), std::invalid_argument);
  EXPECT_EQ(modelFileError([&] {
              r.read({"config", "nope"});
            }),
            ModelFileError::Kind::MissingEntry);
}

TEST_F(ArchiveReaderTest, FlippedByteInAReadEntryIsAChecksumMismatchNamingTheFile) {
  kdes::test::flipFloatPayload(path, kAValue, 9);
  const ArchiveReader r(path.string());  // the structure is intact
  std::string msg;
  std::vector<float> buf(30);
  EXPECT_EQ(modelFileError([&] { r.readMatrix("features/a", buf.data(), 6, 5); }, &msg),
            ModelFileError::Kind::ChecksumMismatch);
  EXPECT_NE(msg.find(path.string()), std::string::npos) << msg;
  EXPECT_NE(msg.find("features/a"), std::string::npos) << msg;
  EXPECT_EQ(modelFileError([&] { r.read({"features/a"}); }, &msg),
            ModelFileError::Kind::ChecksumMismatch);
  EXPECT_NE(msg.find("features/a"), std::string::npos) << msg;
  // The other entries still read, and a full load still fails.
  EXPECT_EQ(readMatrix(r, "features/b", 6, 4), std::vector<float>(24, kBValue));
  EXPECT_EQ(modelFileError([&] { ModelArchive::load(path.string()); }, &msg),
            ModelFileError::Kind::ChecksumMismatch);
  EXPECT_NE(msg.find("checksum mismatch in entry 'features/a'"), std::string::npos) << msg;
}

TEST_F(ArchiveReaderTest, ChangedStoredChecksumFailsTheRootChecksum) {
  {
    H5::H5File f(path.string(), H5F_ACC_RDWR);
    H5::Attribute attr = f.openDataSet("features/b").openAttribute(ModelArchive::checksumAttribute(ModelArchive::kFormatVersion));
    std::uint64_t sum = 0;
    attr.read(H5::PredType::NATIVE_UINT64, &sum);
    sum ^= 1;
    attr.write(H5::PredType::NATIVE_UINT64, &sum);
  }
  std::string msg;
  EXPECT_EQ(modelFileError([&] { ArchiveReader r(path.string()); }, &msg),
            ModelFileError::Kind::ChecksumMismatch);
  EXPECT_NE(msg.find("root checksum mismatch"), std::string::npos) << msg;
  EXPECT_NE(msg.find(path.string()), std::string::npos) << msg;
  // ModelArchive::load reports it as before: the entry whose checksum does not match.
  EXPECT_EQ(modelFileError([&] { ModelArchive::load(path.string()); }, &msg),
            ModelFileError::Kind::ChecksumMismatch);
  EXPECT_NE(msg.find("checksum mismatch in entry 'features/b'"), std::string::npos) << msg;
}

TEST_F(ArchiveReaderTest, AddedOrRemovedEntryFailsTheRootChecksumEvenWithTheCountFixed) {
  const fs::path added = tmp.path() / "added.h5", removed = tmp.path() / "removed.h5";
  fs::copy_file(path, added);
  fs::copy_file(path, removed);
  auto setCount = [](H5::H5File& f, std::int64_t delta) {
    H5::Attribute a = f.openGroup("/").openAttribute("entry_count");
    std::uint64_t n = 0;
    a.read(H5::PredType::NATIVE_UINT64, &n);
    n = static_cast<std::uint64_t>(static_cast<std::int64_t>(n) + delta);
    a.write(H5::PredType::NATIVE_UINT64, &n);
  };
  {  // a well-formed extra entry with its own correct checksum, and entry_count + 1
    ModelArchive::Entry e;
    e.kind = EK::String;
    e.text = "x";
    H5::H5File f(added.string(), H5F_ACC_RDWR);
    auto fixed = [](std::size_t n) {
      H5::StrType t(H5::PredType::C_S1, n);
      t.setStrpad(H5T_STR_NULLPAD);
      return t;
    };
    H5::DataSet ds = f.createDataSet("extra", fixed(1), H5::DataSpace(H5S_SCALAR));
    ds.write("x", fixed(1));
    ds.createAttribute("kind", fixed(6), H5::DataSpace(H5S_SCALAR)).write(fixed(6), "string");
    const std::uint64_t sum = ModelArchive::entryChecksum("extra", e);
    ds.createAttribute(ModelArchive::checksumAttribute(ModelArchive::kFormatVersion), H5::PredType::STD_U64LE, H5::DataSpace(H5S_SCALAR))
        .write(H5::PredType::NATIVE_UINT64, &sum);
    setCount(f, +1);
  }
  {  // an unread entry removed, and entry_count - 1
    H5::H5File f(removed.string(), H5F_ACC_RDWR);
    f.unlink("features/b");
    setCount(f, -1);
  }
  for (const fs::path& p : {added, removed}) {
    std::string msg;
    EXPECT_EQ(modelFileError([&] { ArchiveReader r(p.string()); }, &msg),
              ModelFileError::Kind::ChecksumMismatch)
        << p;
    EXPECT_NE(msg.find("root checksum mismatch"), std::string::npos) << msg;
    EXPECT_EQ(modelFileError([&] { ModelArchive::load(p.string()); }),
              ModelFileError::Kind::ChecksumMismatch)
        << p;
  }
  {  // without fixing the count: the count fails first
    H5::H5File f(removed.string(), H5F_ACC_RDWR);
    setCount(f, +1);
  }
  std::string msg;
  EXPECT_EQ(modelFileError([&] { ArchiveReader r(removed.string()); }, &msg),
            ModelFileError::Kind::ChecksumMismatch);
  EXPECT_NE(msg.find("entries missing or added"), std::string::npos) << msg;
}

TEST_F(ArchiveReaderTest, TruncatedAndMissingFilesFailClearly) {
  const auto bytes = kdes::test::readFileBytes(path);
  for (double frac : {0.9, 0.5, 0.1}) {
    const fs::path p = tmp.path() / "cut.h5";
    kdes::test::writeFileBytes(
        p,
        std::vector<char>(bytes.begin(), bytes.begin() + static_cast<long>(frac * bytes.size())));
    std::string msg;
    EXPECT_EQ(modelFileError([&] { ArchiveReader r(p.string()); }, &msg),
              ModelFileError::Kind::NotModelFile)
        << msg;
    EXPECT_NE(msg.find("cut.h5"), std::string::npos) << msg;
    EXPECT_NE(msg.find("truncated"), std::string::npos) << msg;
  }
  std::string msg;
  EXPECT_EQ(modelFileError([&] { ArchiveReader r((tmp.path() / "absent.h5").string()); }, &msg),
            ModelFileError::Kind::Io);
  EXPECT_NE(msg.find("absent.h5"), std::string::npos) << msg;
}

TEST_F(ArchiveReaderTest, MovedReaderKeepsTheFileAndClosesItOnce) {
  ArchiveReader a(path.string());
  ArchiveReader b(std::move(a));
  EXPECT_EQ(readMatrix(b, "features/b", 6, 4), std::vector<float>(24, kBValue));
  ArchiveReader c(path.string());
  c = std::move(b);
  EXPECT_EQ(readMatrix(c, "features/a", 6, 5), std::vector<float>(30, kAValue));
  EXPECT_GT(H5Fget_obj_count(H5F_OBJ_ALL, H5F_OBJ_FILE), 0);
  { ArchiveReader gone(std::move(c)); }
  EXPECT_EQ(
      H5Fget_obj_count(H5F_OBJ_ALL, H5F_OBJ_FILE | H5F_OBJ_DATASET | H5F_OBJ_GROUP | H5F_OBJ_ATTR),
      0);
}
