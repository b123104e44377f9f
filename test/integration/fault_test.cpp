// Fault injection for kdes_extract (issue 8): the process is SIGKILLed at several points
// (after N part files, after seeded random delays, twice in a row), restarted, and the
// final features.h5 must equal an uninterrupted run's entry by entry, bit for bit. A
// file-size limit (RLIMIT_FSIZE with SIGXFSZ ignored: writes fail with EFBIG, as on a full
// disk) must give exit code 2 and a message naming the file, and leave only complete,
// readable part files, from which a rerun finishes the job.
//
// The test drives the built app (KDES_BINARY_DIR/apps/kdes_extract) and skips when it is
// not built. Subset: two instances of data/synthetic (30 frames), depth-gradient + size,
// 20 words from at most 30 frames, 4 frames per part file.
#include <gtest/gtest.h>

#include <Eigen/Core>
#include <cstring>
#include <fstream>
#include <iterator>
#include <random>

#include "fault_runner.h"
#include "kdes/io/model_archive.h"
#include "test_utils.h"

namespace fs = std::filesystem;
using kdes::io::ModelArchive;
using kdes::test::RunOptions;
using kdes::test::RunResult;

namespace {

constexpr int kFrames = 30;  // box_1 and mug_2: 3 videos x 5 frames each
constexpr int kBatch = 4;    // -> 8 part files

class FaultTest : public ::testing::Test {
 protected:
  void SetUp() override {
    KDES_REQUIRE_APP("kdes_extract");
    data_ = kdes::test::sourceDir() / "data" / "synthetic";
    KDES_REQUIRE_PATH(data_);
    config_ = tmp_.path() / "config.json";
    std::ofstream(config_) << R"({"codebook":{"words":20,"max_frames":30}})";
  }

  std::vector<std::string> args(const fs::path& out, int threads, const std::string& stage = "all") const {
    return {data_.string(), "-o", out.string(), "--descriptors", "depth-gradient,size", "--config", config_.string(),
            "--instance", "box_1,mug_2", "--batch", std::to_string(kBatch), "--threads", std::to_string(threads),
            "--stage", stage};
  }

  RunResult run(const fs::path& out, int threads, RunOptions o = {}, const std::string& stage = "all") {
    o.parts_dir = out / "parts";
    const fs::path log = tmp_.path() / ("log-" + std::to_string(runs_++) + ".txt");
    return kdes::test::runApp("kdes_extract", args(out, threads, stage), log, o);
  }

  /// The uninterrupted run (one thread) every interrupted run is compared with.
  fs::path reference() {
    const fs::path out = tmp_.path() / "reference";
    const RunResult r = run(out, 1);
    EXPECT_EQ(r.exit_code, 0) << r.output;
    EXPECT_TRUE(fs::exists(out / "features.h5")) << r.output;
    ref_seconds_ = r.seconds;
    return out / "features.h5";
  }

  kdes::test::TempDir tmp_{"kdes_fault"};
  fs::path data_, config_;
  int runs_ = 0;
  double ref_seconds_ = 0;
};

/// Every entry of the two archives equal: same names, kinds, shapes, bytes.
void expectSameArchive(const fs::path& a_path, const fs::path& b_path) {
  const ModelArchive a = ModelArchive::load(a_path.string()), b = ModelArchive::load(b_path.string());
  ASSERT_EQ(a.names(), b.names());
  for (const auto& n : a.names()) {
    ASSERT_EQ(a.kind(n), b.kind(n)) << n;
    switch (a.kind(n)) {
      case ModelArchive::EntryKind::MatrixF32: {
        const auto x = a.getMatrix<Eigen::MatrixXf>(n), y = b.getMatrix<Eigen::MatrixXf>(n);
        ASSERT_EQ(x.rows(), y.rows()) << n;
        ASSERT_EQ(x.cols(), y.cols()) << n;
        EXPECT_EQ(0, std::memcmp(x.data(), y.data(), sizeof(float) * x.size())) << n << " differs";
        break;
      }
      case ModelArchive::EntryKind::MatrixF64: {
        const auto x = a.getMatrix<Eigen::MatrixXd>(n), y = b.getMatrix<Eigen::MatrixXd>(n);
        ASSERT_EQ(x.rows(), y.rows()) << n;
        ASSERT_EQ(x.cols(), y.cols()) << n;
        EXPECT_EQ(0, std::memcmp(x.data(), y.data(), sizeof(double) * x.size())) << n << " differs";
        break;
      }
      case ModelArchive::EntryKind::VectorI32: EXPECT_EQ(a.getInts(n), b.getInts(n)) << n; break;
      case ModelArchive::EntryKind::String: EXPECT_EQ(a.getString(n), b.getString(n)) << n; break;
      case ModelArchive::EntryKind::Json: EXPECT_EQ(a.getJson(n), b.getJson(n)) << n; break;
    }
  }
}

/// Number of frames (described + failed) in every part file of `parts`; each must load.
int framesInParts(const fs::path& parts) {
  int n = 0;
  for (const auto& e : fs::directory_iterator(parts)) {
    const std::string name = e.path().filename().string();
    if (name.rfind("part-", 0) != 0 || e.path().extension() != ".h5") continue;
    ModelArchive p;
    EXPECT_NO_THROW(p = ModelArchive::load(e.path().string())) << "part file not readable: " << e.path();
    if (p.contains("frames/category")) n += static_cast<int>(p.getJson("frames/category").size());
  }
  return n;
}

std::string readAll(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>()};
}

/// Names of the hidden files (writers' temporaries) directly in `dir`.
std::vector<std::string> hiddenFiles(const fs::path& dir) {
  std::vector<std::string> out;
  for (const auto& e : fs::directory_iterator(dir))
    if (e.path().filename().string()[0] == '.') out.push_back(e.path().filename().string());
  return out;
}

/// No visible file that is not a complete store (temporaries are hidden: ".name.tmp-...").
void expectOnlyCompleteFiles(const fs::path& out) {
  for (const auto& e : fs::recursive_directory_iterator(out)) {
    if (!e.is_regular_file()) continue;
    const std::string name = e.path().filename().string();
    if (name[0] == '.') continue;
    EXPECT_NO_THROW(ModelArchive::load(e.path().string())) << "partial or corrupt output file " << e.path();
  }
}

TEST_F(FaultTest, ReferenceRunIsCompleteAndThreadIndependent) {
  const fs::path ref = reference();
  const ModelArchive a = ModelArchive::load(ref.string());
  EXPECT_EQ(static_cast<int>(a.getJson("frames/category").size()), kFrames);
  EXPECT_EQ(kFrames / kBatch + 1, kdes::test::countParts(ref.parent_path() / "parts"));
  // Two threads give the same store (the interrupted runs below use two).
  const fs::path out = tmp_.path() / "two-threads";
  const RunResult r = run(out, 2);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  expectSameArchive(ref, out / "features.h5");
}

TEST_F(FaultTest, KilledAfterPartFilesResumesToTheSameStore) {
  const fs::path ref = reference();
  for (int parts : {1, 4, 7}) {
    SCOPED_TRACE("killed after " + std::to_string(parts) + " part files");
    const fs::path out = tmp_.path() / ("kill-parts-" + std::to_string(parts));
    RunOptions o;
    o.kill_after_parts = parts;
    const RunResult killed = run(out, 2, o);
    ASSERT_TRUE(killed.killed) << "finished before the kill (exit " << killed.exit_code << "): " << killed.output;
    EXPECT_FALSE(fs::exists(out / "features.h5"));
    const int kept = framesInParts(out / "parts");
    EXPECT_GE(kept, parts * kBatch);
    EXPECT_LT(kept, kFrames);
    expectOnlyCompleteFiles(out);
    const RunResult resumed = run(out, 2);
    ASSERT_EQ(resumed.exit_code, 0) << resumed.output;
    EXPECT_NE(resumed.output.find("resuming: " + std::to_string(kept) + " of 30"), std::string::npos)
        << resumed.output;
    expectSameArchive(ref, out / "features.h5");
    expectOnlyCompleteFiles(out);
  }
}

TEST_F(FaultTest, KilledAtRandomTimesAndTwiceResumesToTheSameStore) {
  const fs::path ref = reference();
  std::mt19937 rng(2011);  // seeded: the same kill points on every run of the test
  std::uniform_real_distribution<double> when(0.05, 1.0);
  int killed_runs = 0;
  for (int trial = 0; trial < 3; ++trial) {
    const fs::path out = tmp_.path() / ("kill-random-" + std::to_string(trial));
    // Kill twice in the last trial: the second run is itself interrupted.
    const int kills = trial == 2 ? 2 : 1;
    for (int k = 0; k < kills; ++k) {
      RunOptions o;
      o.kill_after_ms = static_cast<int>(1000 * ref_seconds_ * when(rng));
      SCOPED_TRACE("trial " + std::to_string(trial) + ": killed after " + std::to_string(o.kill_after_ms) + " ms");
      const RunResult r = run(out, 2, o);
      if (r.killed) ++killed_runs;
      else ASSERT_EQ(r.exit_code, 0) << r.output;  // finished first: a valid (uninterrupted) run
      if (fs::exists(out)) expectOnlyCompleteFiles(out);
    }
    const RunResult resumed = run(out, 2);
    ASSERT_EQ(resumed.exit_code, 0) << resumed.output;
    expectSameArchive(ref, out / "features.h5");
  }
  EXPECT_GE(killed_runs, 2) << "the random delays should interrupt most runs";
}

TEST_F(FaultTest, FileSizeLimitGivesAClearErrorAndAResumableState) {
  // libhdf5 1.10 segfaulted in H5F__close when a real file was closed after a failed
  // write; the archive writer reserves the file's space before HDF5 writes, so this is an
  // ordinary write error (docs/reliability.md, defect 1).
  const fs::path ref = reference();
  // (a) The limit hits the first part file (16 kB > 12 kB): nothing but the codebooks.
  {
    const fs::path out = tmp_.path() / "limit-parts";
    ASSERT_EQ(run(out, 2, {}, "codebooks").exit_code, 0);
    RunOptions o;
    o.file_size_limit = 12000;
    const RunResult r = run(out, 2, o);
    EXPECT_EQ(r.exit_code, 2) << r.output;
    EXPECT_NE(r.output.find((out / "parts").string() + "/part-"), std::string::npos)
        << "the message should name the part file: " << r.output;
    EXPECT_NE(r.output.find("File too large"), std::string::npos) << "the message should say why: " << r.output;
    EXPECT_EQ(r.signal, 0) << r.output;
    EXPECT_EQ(0, kdes::test::countParts(out / "parts"));
    EXPECT_FALSE(fs::exists(out / "features.h5"));
    expectOnlyCompleteFiles(out);
    const RunResult resumed = run(out, 2);
    ASSERT_EQ(resumed.exit_code, 0) << resumed.output;
    expectSameArchive(ref, out / "features.h5");
  }
  // (b) Parts (16 kB) fit, the merged store (about 75 kB) does not: every part is kept.
  {
    const fs::path out = tmp_.path() / "limit-merge";
    RunOptions o;
    o.file_size_limit = 48000;
    const RunResult r = run(out, 2, o);
    EXPECT_EQ(r.exit_code, 2) << r.output;
    EXPECT_NE(r.output.find((out / "features.h5").string()), std::string::npos)
        << "the message should name features.h5: " << r.output;
    EXPECT_NE(r.output.find("File too large"), std::string::npos) << "the message should say why: " << r.output;
    EXPECT_EQ(r.signal, 0) << r.output;
    EXPECT_FALSE(fs::exists(out / "features.h5"));
    EXPECT_EQ(kFrames, framesInParts(out / "parts"));
    expectOnlyCompleteFiles(out);
    const RunResult resumed = run(out, 2);
    ASSERT_EQ(resumed.exit_code, 0) << resumed.output;
    EXPECT_NE(resumed.output.find("resuming: 30 of 30"), std::string::npos) << resumed.output;
    expectSameArchive(ref, out / "features.h5");
  }
  // (c) A finished folder merged again under the limit (features.h5 is streamed to a
  // temporary whose space is reserved first): the previous features.h5 stays as it was, the
  // temporary is gone, and so is the one a merge killed earlier left behind.
  {
    const fs::path out = tmp_.path() / "limit-remerge";
    ASSERT_EQ(run(out, 2).exit_code, 0);
    const std::string before = readAll(out / "features.h5");
    std::ofstream(out / ".features.h5.tmp.Kill3d") << std::string(4096, 'x');
    RunOptions o;
    o.file_size_limit = 48000;
    const RunResult r = run(out, 2, o);
    EXPECT_EQ(r.exit_code, 2) << r.output;
    EXPECT_EQ(r.signal, 0) << r.output;
    EXPECT_NE(r.output.find((out / "features.h5").string()), std::string::npos) << r.output;
    EXPECT_NE(r.output.find("File too large"), std::string::npos) << r.output;
    EXPECT_TRUE(readAll(out / "features.h5") == before) << "the previous store was changed";
    EXPECT_TRUE(hiddenFiles(out).empty()) << hiddenFiles(out).front();
    expectOnlyCompleteFiles(out);
  }
}

}  // namespace
