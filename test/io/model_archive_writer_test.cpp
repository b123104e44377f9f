// ModelArchiveWriter: archives whose matrices are streamed row block by row block must be
// exactly the archives ModelArchive::save writes (loaded by ModelArchive::load unchanged),
// in any row order, and every failure (full disk, file-size limit, a writer given up
// half-way) must be a clear error that leaves the previous file untouched and no
// temporary behind.
#include "kdes/io/model_archive_writer.h"

#include <gtest/gtest.h>
#include <signal.h>
#include <sys/mount.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <Eigen/Core>
#include <algorithm>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <numeric>
#include <random>

#include "kdes/io/model_archive.h"
#include "test_utils.h"

namespace fs = std::filesystem;
using kdes::io::ModelArchive;
using kdes::io::ModelArchiveWriter;
using kdes::io::ModelFileError;
using EK = ModelArchive::EntryKind;

namespace {


/// Files of `dir` whose names start with '.' (the writers' temporaries).
std::vector<std::string> hiddenFiles(const fs::path& dir) {
  std::vector<std::string> out;
  for (const auto& e : fs::directory_iterator(dir))
    if (e.path().filename().string()[0] == '.') out.push_back(e.path().filename().string());
  return out;
}

/// Small entries of every kind.
ModelArchive smallEntries() {
  ModelArchive a;
  Eigen::MatrixXf f(3, 4);
  for (int i = 0; i < f.size(); ++i) f(i) = 0.25f * static_cast<float>(i) - 1.0f;
  a.putMatrix("pooling/depth_gradient/words", f);
  a.putMatrix("pooling/depth_gradient/G", Eigen::MatrixXd::Random(5, 2).eval());
  a.putInts("frames/instance", {3, 1, -2, 7});
  a.putString("store/kind", "héllo, model");
  a.putJson("config", {{"name", "depth_gradient"}, {"gamma", 0.001}, {"levels", {1, 2, 3}}});
  a.putStrings("frames/category", {"apple", "ball"});
  a.putScalar("pca/scale", 2.5);
  a.putMatrix("empty", Eigen::MatrixXf(0, 7));
  return a;
}

/// A rows x cols row-major matrix whose every value is distinct.
template <typename T>
std::vector<T> values(std::size_t rows, std::size_t cols, T offset) {
  std::vector<T> v(rows * cols);
  for (std::size_t i = 0; i < v.size(); ++i) v[i] = offset + static_cast<T>(i) * static_cast<T>(0.5);
  return v;
}

/// Every entry of the two archives equal: same names, kinds, shapes and values.
void expectSameArchive(const ModelArchive& a, const ModelArchive& b) {
  ASSERT_EQ(a.names(), b.names());
  for (const auto& n : a.names()) {
    ASSERT_EQ(a.kind(n), b.kind(n)) << n;
    switch (a.kind(n)) {
      case EK::MatrixF32:
      case EK::MatrixF64: {
        const auto& x = a.matrixEntry(n, a.kind(n), -1, -1);
        const auto& y = b.matrixEntry(n, a.kind(n), -1, -1);
        EXPECT_EQ(x.shape, y.shape) << n;
        EXPECT_EQ(x.f32, y.f32) << n;
        EXPECT_EQ(x.f64, y.f64) << n;
        break;
      }
      case EK::VectorI32: EXPECT_EQ(a.getInts(n), b.getInts(n)) << n; break;
      default: EXPECT_EQ(a.getString(n), b.getString(n)) << n; break;
    }
  }
}

/// The streamed content of most tests: the small entries plus two streamed matrices.
struct Content {
  ModelArchive small = smallEntries();
  std::vector<float> x = values<float>(37, 5, 1.0f);    // features/x: 37 x 5
  std::vector<double> y = values<double>(6, 3, -3.0);   // features/y: 6 x 3
  void declare(ModelArchiveWriter& w) const {
    w.put(small);
    w.declareMatrix("features/x", EK::MatrixF32, 37, 5);
    w.declareMatrix("features/y", EK::MatrixF64, 6, 3);
    w.declareMatrix("features/none", EK::MatrixF32, 0, 9);
    w.declareMatrix("features/narrow", EK::MatrixF32, 4, 0);
  }
  ModelArchive inMemory() const {
    ModelArchive a = small;
    a.putMatrixRowMajor("features/x", 37, 5, x);
    a.putMatrixRowMajor("features/y", 6, 3, y);
    a.putMatrixRowMajor("features/none", 0, 9, std::vector<float>{});
    a.putMatrixRowMajor("features/narrow", 4, 0, std::vector<float>{});
    return a;
  }
  void writeAll(ModelArchiveWriter& w) const {
    for (std::size_t r = 0; r < 37; r += 8) w.writeRows("features/x", r, std::min<std::size_t>(8, 37 - r), x.data() + r * 5);
    w.writeRows("features/y", 0, 6, y.data());
    w.writeRows("features/narrow", 0, 4, static_cast<const float*>(nullptr));
  }
  void write(const fs::path& p) const {
    ModelArchiveWriter w(p.string());
    declare(w);
    w.open();
    writeAll(w);
    w.commit();
  }
};

}  // namespace

TEST(ModelArchiveWriter, EveryEntryKindRoundTripsAndEqualsTheInMemorySave) {
  kdes::test::TempDir tmp("archive_writer");
  const Content c;
  const fs::path streamed = tmp.path() / "streamed.h5", saved = tmp.path() / "saved.h5";
  c.write(streamed);
  c.inMemory().save(saved.string());
  const ModelArchive a = ModelArchive::load(streamed.string());
  expectSameArchive(a, c.inMemory());
  expectSameArchive(a, ModelArchive::load(saved.string()));
  EXPECT_EQ(a.getMatrix<Eigen::MatrixXf>("features/x")(36, 4), c.x[36 * 5 + 4]);
  EXPECT_EQ(a.getMatrix<Eigen::MatrixXd>("features/y")(5, 2), c.y[17]);
  EXPECT_EQ(a.getMatrix<Eigen::MatrixXf>("features/narrow").rows(), 4);
  // Same layout as the whole save: the very same bytes.
  EXPECT_TRUE(kdes::test::readFileBytes(streamed) == kdes::test::readFileBytes(saved))
      << "streamed " << fs::file_size(streamed) << " bytes, saved " << fs::file_size(saved) << " bytes";
  // The superblock of the closed file: version 2, status flags cleared.
  const std::vector<char> b = kdes::test::readFileBytes(streamed);
  ASSERT_GE(b.size(), 48u);
  EXPECT_EQ(b[8], 2);
  EXPECT_EQ(b[11], 0) << "file still marked open for writing";
  EXPECT_TRUE(hiddenFiles(tmp.path()).empty());
}

TEST(ModelArchiveWriter, RowsInAnyOrderAndRewrittenRowsGiveTheSameFile) {
  kdes::test::TempDir tmp("archive_writer");
  const std::size_t rows = 101, cols = 13;
  const std::vector<float> v = values<float>(rows, cols, -7.0f);
  // Blocks of 1-7 consecutive rows, written in a seeded random order; some rows are first
  // written with garbage, then rewritten.
  std::mt19937 rng(8);
  std::vector<std::pair<std::size_t, std::size_t>> blocks;
  for (std::size_t r = 0; r < rows;) {
    const std::size_t n = std::min<std::size_t>(1 + rng() % 7, rows - r);
    blocks.push_back({r, n});
    r += n;
  }
  std::shuffle(blocks.begin(), blocks.end(), rng);
  ASSERT_NE(blocks.front().first, 0u);  // really out of order
  const fs::path p = tmp.path() / "shuffled.h5";
  {
    ModelArchiveWriter w(p.string());
    w.declareMatrix("features/x", EK::MatrixF32, rows, cols);
    w.open();
    const std::vector<float> garbage(5 * cols, 1e30f);
    w.writeRows("features/x", 40, 5, garbage.data());
    for (const auto& [r, n] : blocks) w.writeRows("features/x", r, n, v.data() + r * cols);
    w.writeRows("features/x", 95, 5, garbage.data());
    w.writeRows("features/x", 95, 5, v.data() + 95 * cols);
    w.commit();
  }
  ModelArchive want;
  want.putMatrixRowMajor("features/x", rows, cols, v);
  const fs::path q = tmp.path() / "saved.h5";
  want.save(q.string());
  expectSameArchive(ModelArchive::load(p.string()), want);
  EXPECT_TRUE(kdes::test::readFileBytes(p) == kdes::test::readFileBytes(q));
}

TEST(ModelArchiveWriter, AFlippedPayloadByteIsAChecksumErrorNamingTheEntry) {
  kdes::test::TempDir tmp("archive_writer");
  const Content c;
  const fs::path p = tmp.path() / "m.h5";
  c.write(p);
  std::vector<char> b = kdes::test::readFileBytes(p);
  // The value of features/x at (20, 3) occurs once in the file: flip one bit of it.
  const float needle = c.x[20 * 5 + 3];
  const char* nb = reinterpret_cast<const char*>(&needle);
  auto at = std::search(b.begin(), b.end(), nb, nb + 4);
  ASSERT_NE(at, b.end());
  ASSERT_EQ(std::search(at + 1, b.end(), nb, nb + 4), b.end());
  at[1] ^= 0x10;
  kdes::test::writeFileBytes(p, b);
  try {
    ModelArchive::load(p.string());
    FAIL() << "a flipped payload bit was not detected";
  } catch (const ModelFileError& e) {
    EXPECT_EQ(e.kind(), ModelFileError::Kind::ChecksumMismatch);
    EXPECT_NE(std::string(e.what()).find("features/x"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find(p.string()), std::string::npos) << e.what();
  }
}

TEST(ModelArchiveWriter, UnwrittenRowsOrAnAbandonedWriterKeepThePreviousFile) {
  kdes::test::TempDir tmp("archive_writer");
  const fs::path p = tmp.path() / "features.h5";
  smallEntries().save(p.string());
  const std::vector<char> before = kdes::test::readFileBytes(p);
  const Content c;
  {  // A row never written: commit refuses, naming the entry and the row.
    ModelArchiveWriter w(p.string());
    c.declare(w);
    w.open();
    c.writeAll(w);
    ModelArchiveWriter w2((tmp.path() / "other.h5").string());
    w2.declareMatrix("features/x", EK::MatrixF32, 4, 5);
    w2.open();
    w2.writeRows("features/x", 0, 3, c.x.data());
    try {
      w2.commit();
      FAIL() << "commit with an unwritten row succeeded";
    } catch (const std::logic_error& e) {
      EXPECT_NE(std::string(e.what()).find("'features/x'"), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("row 3"), std::string::npos) << e.what();
    }
    EXPECT_FALSE(hiddenFiles(tmp.path()).empty());  // both writers' temporaries, until they go
  }  // both abandoned without commit
  EXPECT_TRUE(kdes::test::readFileBytes(p) == before);
  EXPECT_FALSE(fs::exists(tmp.path() / "other.h5"));
  EXPECT_TRUE(hiddenFiles(tmp.path()).empty());
}

TEST(ModelArchiveWriter, MisuseIsAClearError) {
  kdes::test::TempDir tmp("archive_writer");
  ModelArchiveWriter w((tmp.path() / "m.h5").string());
  w.put(smallEntries());
  w.declareMatrix("features/x", EK::MatrixF32, 3, 2);
  EXPECT_THROW(w.declareMatrix("features/x", EK::MatrixF32, 3, 2), std::invalid_argument);  // twice
  EXPECT_THROW(w.declareMatrix("config", EK::MatrixF32, 3, 2), std::invalid_argument);      // a small entry
  EXPECT_THROW(w.declareMatrix("features", EK::MatrixF32, 3, 2), std::invalid_argument);    // a group
  EXPECT_THROW(w.declareMatrix("bad name", EK::MatrixF32, 3, 2), std::invalid_argument);
  EXPECT_THROW(w.declareMatrix("ints", EK::VectorI32, 3, 2), std::invalid_argument);
  const float f[6] = {1, 2, 3, 4, 5, 6};
  const double d[6] = {1, 2, 3, 4, 5, 6};
  EXPECT_THROW(w.writeRows("features/x", 0, 1, f), std::logic_error);  // not open yet
  w.open();
  EXPECT_THROW(w.declareMatrix("features/z", EK::MatrixF32, 3, 2), std::logic_error);
  EXPECT_THROW(w.writeRows("features/nope", 0, 1, f), std::invalid_argument);
  EXPECT_THROW(w.writeRows("features/x", 2, 2, f), std::invalid_argument);  // rows 2, 3 of 3
  EXPECT_THROW(w.writeRows("features/x", 0, 1, d), std::invalid_argument);  // doubles into f32
  w.writeRows("features/x", 0, 3, f);
  w.commit();
  EXPECT_EQ(ModelArchive::load((tmp.path() / "m.h5").string()).getMatrix<Eigen::MatrixXf>("features/x")(2, 1), 6.f);
  EXPECT_THROW(w.commit(), std::logic_error);
}

TEST(ModelArchiveWriter, FileSizeLimitIsAClearErrorAndKeepsThePreviousFile) {
  // A 64 kB RLIMIT_FSIZE (SIGXFSZ ignored: writes fail with EFBIG, as on a full disk), set
  // in a child process so the test process keeps its own limits; the archive is ~400 kB.
  kdes::test::TempDir tmp("archive_writer");
  const fs::path p = tmp.path() / "features.h5";
  smallEntries().save(p.string());
  const std::vector<char> before = kdes::test::readFileBytes(p);
  const std::vector<float> big = values<float>(1000, 100, 0.f);
  int fds[2];
  ASSERT_EQ(::pipe(fds), 0);
  const pid_t pid = ::fork();
  if (pid == 0) {
    ::close(fds[0]);
    ::signal(SIGXFSZ, SIG_IGN);
    rlimit r{64000, 64000};
    ::setrlimit(RLIMIT_FSIZE, &r);
    std::string msg = "no error";
    int code = 1;
    try {
      ModelArchiveWriter w(p.string());
      w.put(smallEntries());
      w.declareMatrix("features/big", EK::MatrixF32, 1000, 100);
      w.open();
      w.writeRows("features/big", 0, 1000, big.data());
      w.commit();
    } catch (const ModelFileError& e) {
      msg = e.what();
      code = e.kind() == ModelFileError::Kind::Io ? 0 : 2;
    } catch (const std::exception& e) {
      msg = std::string("other exception: ") + e.what();
    }
    if (::write(fds[1], msg.data(), msg.size()) < 0) code = 3;
    ::_exit(code);
  }
  ASSERT_GT(pid, 0);
  ::close(fds[1]);
  std::string msg;
  char buf[512];
  for (ssize_t n; (n = ::read(fds[0], buf, sizeof buf)) > 0;) msg.append(buf, static_cast<std::size_t>(n));
  ::close(fds[0]);
  int status = 0;
  ASSERT_EQ(::waitpid(pid, &status, 0), pid);
  ASSERT_TRUE(WIFEXITED(status)) << "the writer crashed (signal " << WTERMSIG(status) << "): " << msg;
  EXPECT_EQ(WEXITSTATUS(status), 0) << msg;
  EXPECT_NE(msg.find(p.string()), std::string::npos) << msg;
  EXPECT_NE(msg.find("File too large"), std::string::npos) << msg;
  EXPECT_TRUE(kdes::test::readFileBytes(p) == before);
  EXPECT_TRUE(hiddenFiles(tmp.path()).empty());
  // Without the limit the same archive is written.
  ModelArchiveWriter w(p.string());
  w.declareMatrix("features/big", EK::MatrixF32, 1000, 100);
  w.open();
  w.writeRows("features/big", 0, 1000, big.data());
  w.commit();
  EXPECT_EQ(ModelArchive::load(p.string()).getMatrix<Eigen::MatrixXf>("features/big")(999, 99), big.back());
}

TEST(ModelArchiveWriter, FullTmpfsIsAClearErrorAndKeepsThePreviousFile) {
  kdes::test::TempDir tmp("archive_writer");
  const fs::path mnt = tmp.path() / "small-disk";
  fs::create_directories(mnt);
  if (::geteuid() != 0 || ::mount("tmpfs", mnt.c_str(), "tmpfs", MS_NOSUID | MS_NODEV, "size=256k") != 0)
    GTEST_SKIP() << "cannot mount a tmpfs here (needs root): " << std::strerror(errno);
  struct Unmount {
    fs::path p;
    ~Unmount() { ::umount2(p.c_str(), MNT_DETACH); }
  } unmount{mnt};
  const fs::path p = mnt / "features.h5";
  smallEntries().save(p.string());
  const std::vector<char> before = kdes::test::readFileBytes(p);
  const std::vector<float> big = values<float>(1000, 100, 0.f);  // 400 kB > 256 kB
  try {
    ModelArchiveWriter w(p.string());
    w.declareMatrix("features/big", EK::MatrixF32, 1000, 100);
    w.open();
    w.writeRows("features/big", 0, 1000, big.data());
    w.commit();
    FAIL() << "a 400 kB archive fit on a 256 kB tmpfs";
  } catch (const ModelFileError& e) {
    EXPECT_EQ(e.kind(), ModelFileError::Kind::Io);
    EXPECT_NE(std::string(e.what()).find(p.string()), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("No space left on device"), std::string::npos) << e.what();
  }
  EXPECT_TRUE(kdes::test::readFileBytes(p) == before);
  EXPECT_TRUE(hiddenFiles(mnt).empty());
  // The space is free again: a store that fits is written.
  ModelArchiveWriter w(p.string());
  w.declareMatrix("features/big", EK::MatrixF32, 200, 100);
  w.open();
  w.writeRows("features/big", 0, 200, big.data());
  w.commit();
  EXPECT_EQ(ModelArchive::load(p.string()).getMatrix<Eigen::MatrixXf>("features/big")(199, 99), big[19999]);
}

TEST(ModelArchiveWriter, StaleTemporariesAreRemovedALiveWritersIsKept) {
  kdes::test::TempDir tmp("archive_writer");
  const fs::path p = tmp.path() / "features.h5";
  kdes::test::writeFileBytes(tmp.path() / ".features.h5.tmp.AbC123", std::vector<char>(1000, 'x'));  // a killed writer's
  kdes::test::writeFileBytes(tmp.path() / ".other.h5.tmp.AbC123", std::vector<char>(10, 'x'));      // another file's
  const Content c;
  ModelArchiveWriter w(p.string());
  c.declare(w);
  w.open();
  EXPECT_EQ(hiddenFiles(tmp.path()).size(), 3u);
  EXPECT_EQ(ModelArchiveWriter::removeStaleTemporaries(p.string()), 1);  // not the live one
  EXPECT_FALSE(fs::exists(tmp.path() / ".features.h5.tmp.AbC123"));
  EXPECT_TRUE(fs::exists(tmp.path() / ".other.h5.tmp.AbC123"));
  EXPECT_EQ(hiddenFiles(tmp.path()).size(), 2u);
  c.writeAll(w);
  w.commit();
  expectSameArchive(ModelArchive::load(p.string()), c.inMemory());
  EXPECT_EQ(ModelArchiveWriter::removeStaleTemporaries(p.string()), 0);
}

TEST(ModelArchiveWriter, ASmallFileReservesWhatItTakesALargeOneABound) {
  // Small: laid out in memory first, so the reservation is the file's size (HDF5 may give
  // back a little unused aggregator space when it closes the file) and a nearly full disk
  // is asked for no more. Large (metadata allowance <= 1/16 of the payload): raw bytes +
  // 64 KiB + 16 KiB per entry and group.
  kdes::test::TempDir tmp("archive_writer");
  const Content c;
  const fs::path p = tmp.path() / "small.h5";
  ModelArchiveWriter w(p.string());
  c.declare(w);
  w.open();
  const std::uint64_t reserved = w.reservedBytes();
  c.writeAll(w);
  w.commit();
  EXPECT_GE(reserved, fs::file_size(p));
  EXPECT_LE(reserved, fs::file_size(p) + 4096) << "file " << fs::file_size(p) << " bytes";
  const std::size_t rows = 1024, cols = 1024;  // 4 MiB
  ModelArchiveWriter big((tmp.path() / "big.h5").string());
  big.declareMatrix("features/x", EK::MatrixF32, rows, cols);
  big.open();
  EXPECT_EQ(big.reservedBytes(), rows * cols * 4 + 64 * 1024 + 16 * 1024 * 3);  // root, features, x
  const std::vector<float> v = values<float>(rows, cols, 0.f);
  big.writeRows("features/x", 0, rows, v.data());
  big.commit();
  EXPECT_LE(fs::file_size(tmp.path() / "big.h5"), rows * cols * 4 + 64 * 1024 + 16 * 1024 * 3);
  EXPECT_EQ(ModelArchive::load((tmp.path() / "big.h5").string()).getMatrix<Eigen::MatrixXf>("features/x")(1023, 1023),
            v.back());
}
