// ModelArchive: round trips, atomic saves, and every way a file can be wrong failing
// with a clear ModelFileError (never a crash, never a silent wrong answer).
#include "kdes/io/model_archive.h"

#include <H5Cpp.h>
#include <gtest/gtest.h>

#include <Eigen/Core>

#include <signal.h>
#include <sys/resource.h>

#include <filesystem>
#include <fstream>
#include <iterator>

#include "test_utils.h"

namespace fs = std::filesystem;
using kdes::io::ModelArchive;
using kdes::io::ModelFileError;

namespace {

ModelArchive sampleArchive() {
  ModelArchive a;
  Eigen::MatrixXf f(3, 4);
  for (int i = 0; i < f.size(); ++i) f(i) = 0.25f * static_cast<float>(i) - 1.0f;
  a.putMatrix("pooling/depth_gradient/words", f);
  Eigen::MatrixXd d = Eigen::MatrixXd::Random(5, 2);
  a.putMatrix("pooling/depth_gradient/G", d);
  a.putInts("learning/labels", {3, 1, -2, 7});
  a.putString("notes", "héllo, model");
  a.putJson("descriptor_set",
            {{"name", "depth_gradient"}, {"gamma", 0.001}, {"levels", {1, 2, 3}}});
  a.putStrings("class_names", {"apple", "ball"});
  a.putScalar("pca/scale", 2.5);
  a.putMatrix("empty", Eigen::MatrixXf(0, 7));
  return a;
}


ModelFileError::Kind loadKind(const fs::path& p, std::string* msg = nullptr) {
  try {
    ModelArchive::load(p.string());
  } catch (const ModelFileError& e) {
    if (msg) *msg = e.what();
    return e.kind();
  }
  ADD_FAILURE() << "loading " << p << " did not fail";
  return ModelFileError::Kind::Io;
}

}  // namespace

TEST(ModelArchive, RoundTripIsExact) {
  kdes::test::TempDir tmp("model_archive");
  const ModelArchive a = sampleArchive();
  const std::string path = (tmp.path() / "m.kdes.h5").string();
  a.save(path);
  const ModelArchive b = ModelArchive::load(path);
  EXPECT_EQ(b.names(), a.names());
  EXPECT_EQ(b.getMatrix<Eigen::MatrixXf>("pooling/depth_gradient/words"),
            a.getMatrix<Eigen::MatrixXf>("pooling/depth_gradient/words"));
  EXPECT_EQ(b.getMatrix<Eigen::MatrixXd>("pooling/depth_gradient/G"),
            a.getMatrix<Eigen::MatrixXd>("pooling/depth_gradient/G"));
  EXPECT_EQ(b.getInts("learning/labels"), (std::vector<int>{3, 1, -2, 7}));
  EXPECT_EQ(b.getString("notes"), "héllo, model");
  EXPECT_EQ(b.getJson("descriptor_set")["gamma"].get<double>(), 0.001);
  EXPECT_EQ(b.getStrings("class_names"), (std::vector<std::string>{"apple", "ball"}));
  EXPECT_EQ(b.getScalar("pca/scale"), 2.5);
  EXPECT_EQ(b.getMatrix<Eigen::MatrixXf>("empty").rows(), 0);
  EXPECT_EQ(b.getMatrix<Eigen::MatrixXf>("empty").cols(), 7);
  EXPECT_EQ(b.source(), path);
  EXPECT_TRUE(b.containsGroup("pooling"));
  EXPECT_TRUE(b.containsGroup("pooling/depth_gradient"));
  EXPECT_FALSE(b.containsGroup("pool"));
  EXPECT_EQ(b.names("pooling/").size(), 2u);
}

TEST(ModelArchive, MatricesKeepRowColumnMeaningInTheFile) {
  // h5py users read shape (rows, cols) with M[i, j] equal to the Eigen M(i, j).
  kdes::test::TempDir tmp("model_archive");
  ModelArchive a;
  Eigen::MatrixXd m(2, 3);
  m << 1, 2, 3, 4, 5, 6;
  a.putMatrix("m", m);
  const std::string path = (tmp.path() / "m.h5").string();
  a.save(path);
  H5::H5File f(path, H5F_ACC_RDONLY);
  H5::DataSet ds = f.openDataSet("m");
  hsize_t dims[2];
  ds.getSpace().getSimpleExtentDims(dims);
  EXPECT_EQ(dims[0], 2u);
  EXPECT_EQ(dims[1], 3u);
  double buf[6];
  ds.read(buf, H5::PredType::NATIVE_DOUBLE);
  EXPECT_EQ(buf[1], 2.0);  // row-major: (0, 1)
  EXPECT_EQ(buf[3], 4.0);  // (1, 0)
}

TEST(ModelArchive, GettersCheckPresenceTypeAndShape) {
  const ModelArchive a = sampleArchive();
  try {
    a.getMatrix<Eigen::MatrixXf>("pooling/spin/words");
    FAIL();
  } catch (const ModelFileError& e) {
    EXPECT_EQ(e.kind(), ModelFileError::Kind::MissingEntry);
    EXPECT_NE(std::string(e.what()).find("pooling/spin/words"), std::string::npos);
  }
  try {
    a.getMatrix<Eigen::MatrixXf>("pooling/depth_gradient/G");  // stored as double
    FAIL();
  } catch (const ModelFileError& e) {
    EXPECT_EQ(e.kind(), ModelFileError::Kind::WrongType);
  }
  try {
    a.getMatrix<Eigen::MatrixXf>("pooling/depth_gradient/words", 3, 5);
    FAIL();
  } catch (const ModelFileError& e) {
    EXPECT_EQ(e.kind(), ModelFileError::Kind::WrongShape);
    EXPECT_NE(std::string(e.what()).find("3 x 4"), std::string::npos) << e.what();
  }
  EXPECT_NO_THROW(a.getMatrix<Eigen::MatrixXf>("pooling/depth_gradient/words", 3, 4));
}

TEST(ModelArchive, RejectsBadNames) {
  ModelArchive a;
  EXPECT_THROW(a.putString("", "x"), std::invalid_argument);
  EXPECT_THROW(a.putString("a//b", "x"), std::invalid_argument);
  EXPECT_THROW(a.putString("a b", "x"), std::invalid_argument);
  a.putString("a/b", "x");
  EXPECT_THROW(a.putString("a", "x"), std::invalid_argument);      // a is a group
  EXPECT_THROW(a.putString("a/b/c", "x"), std::invalid_argument);  // a/b is an entry
}

TEST(ModelArchive, SaveIsAtomicAndLeavesNoTemporaries) {
  kdes::test::TempDir tmp("model_archive");
  const std::string path = (tmp.path() / "m.h5").string();
  sampleArchive().save(path);
  ModelArchive other;
  other.putString("x", "second version");
  other.save(path);  // replaces
  EXPECT_EQ(ModelArchive::load(path).getString("x"), "second version");
  int files = 0;
  for (const auto& e : fs::directory_iterator(tmp.path())) {
    ++files;
    EXPECT_EQ(e.path().filename(), "m.h5");
  }
  EXPECT_EQ(files, 1);
  // Unwritable folder: a clear Io error, and the old file is untouched.
  EXPECT_THROW(other.save((tmp.path() / "no_such_dir" / "m.h5").string()), ModelFileError);
}

TEST(ModelArchive, SameArchiveGivesTheSameBytes) {
  // No object timestamps are stored: saving twice (or on another day) writes the same file.
  kdes::test::TempDir tmp("model_archive");
  const ModelArchive a = sampleArchive();
  a.save((tmp.path() / "a.h5").string());
  a.save((tmp.path() / "b.h5").string());
  const auto x = kdes::test::readFileBytes(tmp.path() / "a.h5"), y = kdes::test::readFileBytes(tmp.path() / "b.h5");
  ASSERT_FALSE(x.empty());
  EXPECT_TRUE(x == y) << "two saves of one archive differ";
  // Nothing of the in-memory file stays open in HDF5.
  EXPECT_EQ(H5Fget_obj_count(H5F_OBJ_ALL, H5F_OBJ_FILE | H5F_OBJ_DATASET | H5F_OBJ_GROUP | H5F_OBJ_ATTR), 0);
}

TEST(ModelArchive, FullDiskIsAClearErrorAndKeepsTheOldFile) {
  // RLIMIT_FSIZE with SIGXFSZ ignored: write() fails with EFBIG, as on a full disk. The
  // file's size is reserved before HDF5 writes to it, so this is an ordinary error of the
  // reservation (libhdf5 1.10 segfaults closing a real file after a failed write).
  kdes::test::TempDir tmp("model_archive");
  const std::string path = (tmp.path() / "m.h5").string();
  ModelArchive old;
  old.putString("notes", "old");
  old.save(path);
  const auto old_bytes = kdes::test::readFileBytes(path);
  ModelArchive big;
  big.putMatrix("m", Eigen::MatrixXf::Constant(200, 200, 1.5f));  // 160 kB
  rlimit saved{};
  ASSERT_EQ(getrlimit(RLIMIT_FSIZE, &saved), 0);
  auto* old_handler = signal(SIGXFSZ, SIG_IGN);
  rlimit lim = saved;
  lim.rlim_cur = 64 * 1024;
  ASSERT_EQ(setrlimit(RLIMIT_FSIZE, &lim), 0);
  std::string msg;
  bool threw = false;
  try {
    big.save(path);
  } catch (const ModelFileError& e) {
    threw = true;
    msg = e.what();
    EXPECT_EQ(e.kind(), ModelFileError::Kind::Io);
  }
  setrlimit(RLIMIT_FSIZE, &saved);
  signal(SIGXFSZ, old_handler);
  ASSERT_TRUE(threw) << "the save under a 64 kB file size limit did not fail";
  EXPECT_NE(msg.find(path), std::string::npos) << msg;
  EXPECT_NE(msg.find("File too large"), std::string::npos) << msg;
  EXPECT_TRUE(kdes::test::readFileBytes(path) == old_bytes) << "the old file was changed";
  int files = 0;
  for (const auto& e : fs::directory_iterator(tmp.path())) {
    ++files;
    (void)e;
  }
  EXPECT_EQ(files, 1) << "a temporary was left behind";
  EXPECT_EQ(ModelArchive::load(path).getString("notes"), "old");
  big.save(path);  // and without the limit it works
  EXPECT_EQ(ModelArchive::load(path).getMatrix<Eigen::MatrixXf>("m")(199, 199), 1.5f);
}

TEST(ModelArchive, MissingFileAndNonHdf5FileFailClearly) {
  kdes::test::TempDir tmp("model_archive");
  std::string msg;
  EXPECT_EQ(loadKind(tmp.path() / "absent.h5", &msg), ModelFileError::Kind::Io);
  EXPECT_NE(msg.find("absent.h5"), std::string::npos);
  kdes::test::writeFileBytes(tmp.path() / "text.h5", {'h', 'e', 'l', 'l', 'o'});
  EXPECT_EQ(loadKind(tmp.path() / "text.h5", &msg), ModelFileError::Kind::NotModelFile);
  EXPECT_NE(msg.find("text.h5"), std::string::npos);
}

TEST(ModelArchive, TruncatedFileFails) {
  kdes::test::TempDir tmp("model_archive");
  const fs::path path = tmp.path() / "m.h5";
  sampleArchive().save(path.string());
  const auto bytes = kdes::test::readFileBytes(path);
  for (double frac : {0.9, 0.5, 0.1}) {
    std::vector<char> cut(bytes.begin(), bytes.begin() + static_cast<long>(frac * bytes.size()));
    const fs::path p = tmp.path() / "cut.h5";
    kdes::test::writeFileBytes(p, cut);
    std::string msg;
    const auto kind = loadKind(p, &msg);
    EXPECT_EQ(kind, ModelFileError::Kind::NotModelFile) << msg;
    EXPECT_NE(msg.find("cut.h5"), std::string::npos);
    EXPECT_NE(msg.find("truncated"), std::string::npos) << msg;
  }
}

TEST(ModelArchive, FlippedPayloadBytesFailTheChecksum) {
  kdes::test::TempDir tmp("model_archive");
  const fs::path path = tmp.path() / "m.h5";
  ModelArchive a;
  Eigen::MatrixXd m = Eigen::MatrixXd::Constant(8, 8, 1.0 / 3.0);
  a.putMatrix("svm/weights", m);
  a.save(path.string());
  auto bytes = kdes::test::readFileBytes(path);
  // Find the payload: 64 copies of the double 1/3.
  const double third = 1.0 / 3.0;
  std::string pattern(reinterpret_cast<const char*>(&third), sizeof third);
  const std::string hay(bytes.begin(), bytes.end());
  const auto pos = hay.find(pattern + pattern + pattern);
  ASSERT_NE(pos, std::string::npos);
  bytes[pos + 20] ^= 0x10;  // one bit of one weight
  const fs::path p = tmp.path() / "flipped.h5";
  kdes::test::writeFileBytes(p, bytes);
  std::string msg;
  EXPECT_EQ(loadKind(p, &msg), ModelFileError::Kind::ChecksumMismatch) << msg;
  EXPECT_NE(msg.find("svm/weights"), std::string::npos) << msg;
  EXPECT_NE(msg.find("flipped.h5"), std::string::npos) << msg;
}

TEST(ModelArchive, FlippedBytesAnywhereNeverLoadSilently) {
  // Flip a byte at many positions (metadata, heap, payload): each load either fails
  // with a ModelFileError or returns exactly the original content (bytes HDF5 never reads).
  kdes::test::TempDir tmp("model_archive");
  const fs::path path = tmp.path() / "m.h5";
  const ModelArchive a = sampleArchive();
  a.save(path.string());
  const auto bytes = kdes::test::readFileBytes(path);
  const fs::path p = tmp.path() / "f.h5";
  int failures = 0, positions = 0;
  for (std::size_t pos = 0; pos < bytes.size(); pos += 37) {
    auto b = bytes;
    b[pos] = static_cast<char>(b[pos] ^ 0xA5);
    kdes::test::writeFileBytes(p, b);
    ++positions;
    try {
      const ModelArchive r = ModelArchive::load(p.string());
      ASSERT_EQ(r.names(), a.names());
      EXPECT_EQ(r.getMatrix<Eigen::MatrixXf>("pooling/depth_gradient/words"),
                a.getMatrix<Eigen::MatrixXf>("pooling/depth_gradient/words"));
      EXPECT_EQ(r.getMatrix<Eigen::MatrixXd>("pooling/depth_gradient/G"),
                a.getMatrix<Eigen::MatrixXd>("pooling/depth_gradient/G"));
      EXPECT_EQ(r.getJson("descriptor_set"), a.getJson("descriptor_set"));
      EXPECT_EQ(r.getString("notes"), a.getString("notes"));
    } catch (const ModelFileError&) {
      ++failures;
    }
  }
  EXPECT_GT(failures, positions / 4);  // most bytes of a small file matter
}

TEST(ModelArchive, OtherVersionFails) {
  kdes::test::TempDir tmp("model_archive");
  const fs::path path = tmp.path() / "m.h5";
  sampleArchive().save(path.string());
  {
    H5::H5File f(path.string(), H5F_ACC_RDWR);
    H5::Group root = f.openGroup("/");
    H5::Attribute attr = root.openAttribute("format_version");
    const std::int32_t v = ModelArchive::kFormatVersion + 1;
    attr.write(H5::PredType::NATIVE_INT32, &v);
  }
  std::string msg;
  EXPECT_EQ(loadKind(path, &msg), ModelFileError::Kind::WrongVersion) << msg;
  EXPECT_NE(msg.find("version " + std::to_string(ModelArchive::kFormatVersion + 1)), std::string::npos) << msg;
  {  // below the oldest version this build reads
    H5::H5File f(path.string(), H5F_ACC_RDWR);
    const std::int32_t v = ModelArchive::kMinFormatVersion - 1;
    f.openGroup("/").openAttribute("format_version").write(H5::PredType::NATIVE_INT32, &v);
  }
  EXPECT_EQ(loadKind(path, &msg), ModelFileError::Kind::WrongVersion) << msg;
}

TEST(ModelArchive, OtherFormatFails) {
  kdes::test::TempDir tmp("model_archive");
  const fs::path path = tmp.path() / "other.h5";
  {
    H5::H5File f(path.string(), H5F_ACC_TRUNC);
    f.createGroup("data");
  }
  std::string msg;
  EXPECT_EQ(loadKind(path, &msg), ModelFileError::Kind::WrongFormat) << msg;
  EXPECT_NE(msg.find("not a kdes model file"), std::string::npos) << msg;
}

TEST(ModelArchive, MissingGroupFails) {
  kdes::test::TempDir tmp("model_archive");
  const fs::path path = tmp.path() / "m.h5";
  sampleArchive().save(path.string());
  {
    H5::H5File f(path.string(), H5F_ACC_RDWR);
    f.unlink("learning");
  }
  std::string msg;
  EXPECT_EQ(loadKind(path, &msg), ModelFileError::Kind::ChecksumMismatch) << msg;
  EXPECT_NE(msg.find("entries missing"), std::string::npos) << msg;
}

TEST(ModelArchive, RenamedEntryFails) {
  kdes::test::TempDir tmp("model_archive");
  const fs::path path = tmp.path() / "m.h5";
  sampleArchive().save(path.string());
  {
    H5::H5File f(path.string(), H5F_ACC_RDWR);
    f.move("notes", "notes2");
  }
  std::string msg;
  EXPECT_EQ(loadKind(path, &msg), ModelFileError::Kind::ChecksumMismatch) << msg;
}
