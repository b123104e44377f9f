// Bad-input corpus (issue 8), built by the test under <build>/test/data/bad/<test name>/
// (nothing binary is committed; each run rebuilds it, and it is left in place so the apps
// can be run on it by hand): truncated PNGs, 8-bit and colour depth maps, swapped colour/depth, empty
// files, all-zero depth, garbage masks and _loc.txt, unreadable files (a folder or a
// dangling link in place of a PNG), crop/depth size mismatch, names that do not parse,
// NaN-filled and garbage PCD clouds, a model of another descriptor set, a feature store
// and a model cut mid-write. Every app must exit with its documented code (docs/cli.md:
// 1 usage, 2 input error, 3 some frames skipped), name the bad file in its message, not
// crash or hang (runs have a timeout), and not leave a partial output.
#include <gtest/gtest.h>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "fault_runner.h"
#include "kdes/io/model_archive.h"
#include "test_utils.h"

namespace fs = std::filesystem;
using kdes::io::ModelArchive;
using kdes::test::RunResult;

namespace {

std::string readBytes(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>()};
}
void writeBytes(const fs::path& p, const std::string& b) { std::ofstream(p, std::ios::binary) << b; }

struct BadFrame {
  std::string frame;  ///< frame name (box_1_1_<n>)
  std::string what;   ///< the defect
  std::string file;   ///< the file the message must name
  bool loadable;      ///< frames::loadFrame succeeds (only the features can fail)
};

class BadInputTest : public ::testing::Test {
 protected:
  void SetUp() override {
    for (const char* a : {"kdes_extract", "kdes_info", "kdes_train", "kdes_predict"}) KDES_REQUIRE_APP(a);
    src_ = kdes::test::sourceDir() / "data" / "synthetic";
    KDES_REQUIRE_PATH(src_);
    // The corpus of this test: <build>/test/data/bad/<test name>/, rebuilt from scratch
    // (tests run as separate processes, possibly in parallel: one folder each).
    bad_root_ = fs::path(KDES_BINARY_DIR) / "test" / "data" / "bad" /
                ::testing::UnitTest::GetInstance()->current_test_info()->name();
    fs::remove_all(bad_root_);
    fs::create_directories(bad_root_);
    config_ = tmp_.path() / "config.json";
    std::ofstream(config_) << R"({"codebook":{"words":20,"max_frames":30}})";
  }

  RunResult run(const std::string& app, const std::vector<std::string>& args) {
    const fs::path log = tmp_.path() / ("log-" + std::to_string(runs_++) + ".txt");
    kdes::test::RunOptions o;
    o.timeout_s = 300;  // generous for sanitizer builds; a hang fails, never blocks
    RunResult r = kdes::test::runApp(app, args, log, o);
    EXPECT_FALSE(r.timed_out) << app << " hung: " << r.output;
    EXPECT_EQ(r.signal, 0) << app << " crashed (signal " << r.signal << "): " << r.output;
    return r;
  }

  std::vector<std::string> extractArgs(const fs::path& data, const fs::path& out) const {
    return {data.string(), "-o", out.string(), "--descriptors", "depth-gradient,size", "--config", config_.string(),
            "--threads", "2", "--batch", "8"};
  }

  /// Features, codebooks and a model of two clean instances (box_1, mug_2).
  void trainGood() {
    good_ = tmp_.path() / "good";
    auto a = extractArgs(src_, good_);
    a.insert(a.end(), {"--instance", "box_1,mug_2"});
    const RunResult e = run("kdes_extract", a);
    ASSERT_EQ(e.exit_code, 0) << e.output;
    const RunResult t = run("kdes_train", {good_.string(), "--save-model", (good_ / "model.h5").string()});
    ASSERT_EQ(t.exit_code, 0) << t.output;
  }

  /// A dataset folder box/box_1 with three clean frames and one bad frame per defect.
  fs::path buildCorpus() {
    const fs::path root = bad_root_ / "dataset", dir = root / "box" / "box_1";
    fs::create_directories(dir);
    const fs::path from = src_ / "box" / "box_1";
    const char* kinds[] = {"crop.png", "depthcrop.png", "maskcrop.png", "loc.txt"};
    for (int i = 1; i <= 3; ++i)
      for (const char* k : kinds) {
        const std::string n = "box_1_1_" + std::to_string(i) + "_" + k;
        fs::copy_file(from / n, dir / n);
      }
    const fs::path depth = from / "box_1_1_4_depthcrop.png", colour = from / "box_1_1_4_crop.png";
    const cv::Mat d = cv::imread(depth.string(), cv::IMREAD_UNCHANGED), c = cv::imread(colour.string(), cv::IMREAD_UNCHANGED);
    EXPECT_EQ(d.type(), CV_16UC1);
    int n = 10;
    // Writes frame box_1_1_<n> from the clean frame 4, then lets `spoil` damage it.
    auto make = [&](const std::string& what, const std::string& kind, bool loadable, auto spoil) {
      const std::string frame = "box_1_1_" + std::to_string(++n);
      for (const char* k : kinds) fs::copy_file(from / (std::string("box_1_1_4_") + k), dir / (frame + "_" + k));
      const fs::path target = dir / (frame + "_" + kind);
      spoil(target);
      bad_.push_back({frame, what, target.string(), loadable});
    };
    const std::string dbytes = readBytes(depth), cbytes = readBytes(colour);
    make("truncated depth PNG", "depthcrop.png", false,
         [&](const fs::path& p) { writeBytes(p, dbytes.substr(0, dbytes.size() / 2)); });
    make("truncated colour PNG", "crop.png", false,
         [&](const fs::path& p) { writeBytes(p, cbytes.substr(0, cbytes.size() / 2)); });
    make("8-bit depth map", "depthcrop.png", false, [&](const fs::path& p) {
      cv::Mat d8;
      d.convertTo(d8, CV_8U, 1.0 / 8);
      cv::imwrite(p.string(), d8);
    });
    make("colour depth map", "depthcrop.png", false, [&](const fs::path& p) {
      cv::Mat d8, d3;
      d.convertTo(d8, CV_8U, 1.0 / 8);
      cv::cvtColor(d8, d3, cv::COLOR_GRAY2BGR);
      cv::imwrite(p.string(), d3);
    });
    make("colour and depth swapped", "depthcrop.png", false, [&](const fs::path& p) {
      writeBytes(p, cbytes);
      writeBytes(p.parent_path() / (p.filename().string().substr(0, p.filename().string().find("depthcrop")) + "crop.png"), dbytes);
    });
    make("empty depth file", "depthcrop.png", false, [&](const fs::path& p) { writeBytes(p, ""); });
    make("zero-size colour file", "crop.png", false, [&](const fs::path& p) { writeBytes(p, ""); });
    make("depth all zeros", "depthcrop.png", false, [&](const fs::path& p) {
      cv::imwrite(p.string(), cv::Mat::zeros(d.size(), CV_16UC1));
    });
    make("garbage mask", "maskcrop.png", false, [&](const fs::path& p) { writeBytes(p, "\x89PNG\r\n\x1a\n garbage"); });
    make("garbage _loc.txt", "loc.txt", false, [&](const fs::path& p) { writeBytes(p, "left,top\n"); });
    make("unreadable depth (a folder)", "depthcrop.png", false, [&](const fs::path& p) {
      fs::remove(p);
      fs::create_directory(p);
    });
    make("unreadable colour (dangling link)", "crop.png", false, [&](const fs::path& p) {
      fs::remove(p);
      fs::create_symlink(p.string() + ".missing", p);
    });
    make("colour and depth of different sizes", "crop.png", false, [&](const fs::path& p) {
      cv::Mat small;
      cv::resize(c, small, cv::Size(c.cols / 2, c.rows / 2));
      cv::imwrite(p.string(), small);
    });
    // Names that do not parse: reported as warnings, not frames.
    writeBytes(dir / "box_1_x_3_depthcrop.png", dbytes);
    writeBytes(dir / "notes.txt", "hello");
    return root;
  }

  kdes::test::TempDir tmp_{"kdes_bad"};
  fs::path bad_root_;  ///< this test's corpus (SetUp)
  fs::path src_, config_, good_;
  std::vector<BadFrame> bad_;
  int runs_ = 0;
};

void expectNamed(const RunResult& r, const std::string& file, const std::string& what) {
  EXPECT_NE(r.output.find(file), std::string::npos) << what << ": the message should name " << file << "\n"
                                                    << r.output;
}

TEST_F(BadInputTest, BadFramesAreSkippedNamedAndListedByEveryApp) {
  trainGood();
  const fs::path data = buildCorpus();

  // kdes_info: frames that cannot be loaded are named; exit 3.
  const RunResult info = run("kdes_info", {data.string(), "--frames", "0"});
  EXPECT_EQ(info.exit_code, 3) << info.output;
  for (const auto& b : bad_)
    if (!b.loadable) expectNamed(info, b.file, "kdes_info, " + b.what);
  expectNamed(info, "box_1_x_3_depthcrop.png", "kdes_info, unparsable name");

  // kdes_extract: every bad frame skipped with its file and reason; the clean ones kept.
  const fs::path out = tmp_.path() / "bad-out";
  auto a = extractArgs(data, out);
  a.insert(a.end(), {"--codebooks", good_.string()});
  const RunResult ex = run("kdes_extract", a);
  EXPECT_EQ(ex.exit_code, 3) << ex.output;
  for (const auto& b : bad_) expectNamed(ex, b.file, "kdes_extract, " + b.what);
  expectNamed(ex, "box_1_x_3_depthcrop.png", "kdes_extract, unparsable name");
  ASSERT_TRUE(fs::exists(out / "features.h5")) << ex.output;
  const ModelArchive store = ModelArchive::load((out / "features.h5").string());
  EXPECT_GE(store.getJson("frames/category").size(), 3u);
  std::vector<std::string> failed = store.getJson("failures/frames");
  EXPECT_EQ(failed.size(), bad_.size());
  EXPECT_EQ(store.getJson("frames/category").size(), 3u) << "only the three clean frames are described";
  for (const auto& b : bad_)
    EXPECT_NE(std::find(failed.begin(), failed.end(), b.frame), failed.end()) << b.what << " not listed in the store";

  // --on-error fail: exit 2 at the first bad frame, no merged store, only complete parts.
  const fs::path out_fail = tmp_.path() / "bad-out-fail";
  a = extractArgs(data, out_fail);
  a.insert(a.end(), {"--codebooks", good_.string(), "--on-error", "fail"});
  const RunResult exf = run("kdes_extract", a);
  EXPECT_EQ(exf.exit_code, 2) << exf.output;
  EXPECT_FALSE(fs::exists(out_fail / "features.h5"));
  for (const auto& e : fs::recursive_directory_iterator(out_fail)) {
    if (e.is_regular_file() && e.path().filename().string()[0] != '.') {
      EXPECT_NO_THROW(ModelArchive::load(e.path().string())) << "partial output " << e.path();
    }
  }

  // kdes_predict on the folder: the good frames are classified, the bad ones named; exit 3.
  const RunResult pr = run("kdes_predict", {"--model", (good_ / "model.h5").string(), data.string()});
  EXPECT_EQ(pr.exit_code, 3) << pr.output;
  for (const auto& b : bad_) expectNamed(pr, b.frame, "kdes_predict, " + b.what);
  for (int i = 1; i <= 3; ++i)
    EXPECT_NE(pr.output.find("box_1_1_" + std::to_string(i) + " "), std::string::npos) << pr.output;
  // ... and on one bad frame file given directly.
  const RunResult pr1 = run("kdes_predict", {"--model", (good_ / "model.h5").string(), bad_.front().file});
  EXPECT_EQ(pr1.exit_code, 2) << pr1.output;  // every input failed: an input error, not a partial failure
  expectNamed(pr1, bad_.front().file, "kdes_predict, single bad frame");
}

TEST_F(BadInputTest, FoldersWithoutFramesAndUnparsableNamesAreInputErrors) {
  const fs::path root = bad_root_ / "names", dir = root / "box" / "box_1";
  fs::create_directories(dir);
  const std::string png = readBytes(src_ / "box" / "box_1" / "box_1_1_1_depthcrop.png");
  for (const char* n : {"box_1_x_3_depthcrop.png", "box__1_1_depthcrop.png", "box_1_1_-1_depthcrop.png", "box_1_1_1_depthcrop.jpg"})
    writeBytes(dir / n, png);
  const RunResult info = run("kdes_info", {root.string()});
  EXPECT_EQ(info.exit_code, 2) << info.output;
  expectNamed(info, root.string(), "kdes_info, no frames");
  const fs::path out = tmp_.path() / "names-out";
  const RunResult ex = run("kdes_extract", {root.string(), "-o", out.string(), "--descriptors", "size"});
  EXPECT_EQ(ex.exit_code, 2) << ex.output;
  expectNamed(ex, root.string(), "kdes_extract, no frames");
  expectNamed(ex, "box_1_x_3_depthcrop.png", "kdes_extract, unparsable name warning");
  EXPECT_FALSE(fs::exists(out / "features.h5"));
  EXPECT_FALSE(fs::exists(out / "codebooks.h5"));
  // A missing folder.
  const RunResult missing = run("kdes_info", {(root / "nope").string()});
  EXPECT_EQ(missing.exit_code, 2) << missing.output;
  expectNamed(missing, (root / "nope").string(), "kdes_info, missing folder");
  // Usage errors.
  EXPECT_EQ(run("kdes_extract", {root.string(), "-o", out.string(), "--descriptors", "no-such"}).exit_code, 1);
  EXPECT_EQ(run("kdes_extract", {root.string(), "-o", out.string(), "--shard", "3/2"}).exit_code, 1);
  EXPECT_EQ(run("kdes_info", {root.string(), "--no-such-flag"}).exit_code, 1);
}

TEST_F(BadInputTest, BadModelsStoresAndCloudsAreNamed) {
  trainGood();
  const fs::path model = good_ / "model.h5", store = good_ / "features.h5";
  const fs::path bad = bad_root_ / "files";
  fs::create_directories(bad);
  const std::string frame = (src_ / "box" / "box_1" / "box_1_1_1_depthcrop.png").string();

  // A model of another descriptor set (size only) against what the user asks for.
  const fs::path size_model = bad / "size-model.h5";
  const RunResult t = run("kdes_train", {good_.string(), "--descriptors", "size", "--save-model", size_model.string()});
  ASSERT_EQ(t.exit_code, 0) << t.output;
  const RunResult other = run("kdes_predict", {"--model", size_model.string(), "--descriptors", "depth-gradient,size", frame});
  EXPECT_EQ(other.exit_code, 2) << other.output;
  expectNamed(other, size_model.string(), "kdes_predict, model of another descriptor set");
  // Codebooks of another descriptor set.
  const RunResult books = run("kdes_extract", {src_.string(), "-o", (bad / "other-books").string(), "--descriptors",
                                               "size", "--instance", "box_1", "--codebooks", good_.string()});
  EXPECT_EQ(books.exit_code, 2) << books.output;
  expectNamed(books, (good_ / "codebooks.h5").string(), "kdes_extract, codebooks of another descriptor set");
  EXPECT_FALSE(fs::exists(bad / "other-books" / "features.h5"));
  // An output folder holding another configuration.
  const RunResult reuse = run("kdes_extract", {src_.string(), "-o", good_.string(), "--descriptors", "size",
                                               "--instance", "box_1"});
  EXPECT_EQ(reuse.exit_code, 2) << reuse.output;

  // A feature store and a model cut mid-write, a model that is a feature store, junk.
  const std::string sbytes = readBytes(store), mbytes = readBytes(model);
  const fs::path cut_store_dir = bad / "cut-store";
  fs::create_directories(cut_store_dir);
  writeBytes(cut_store_dir / "features.h5", sbytes.substr(0, sbytes.size() * 2 / 3));
  fs::copy_file(good_ / "codebooks.h5", cut_store_dir / "codebooks.h5");
  const RunResult tr = run("kdes_train", {cut_store_dir.string(), "--save-model", (cut_store_dir / "model.h5").string()});
  EXPECT_EQ(tr.exit_code, 2) << tr.output;
  expectNamed(tr, (cut_store_dir / "features.h5").string(), "kdes_train, cut store");
  EXPECT_FALSE(fs::exists(cut_store_dir / "model.h5")) << "kdes_train wrote a model from a cut store";
  const fs::path cut_model = bad / "cut-model.h5", junk = bad / "junk.h5";
  writeBytes(cut_model, mbytes.substr(0, mbytes.size() / 2));
  writeBytes(junk, "not an hdf5 file at all");
  for (const fs::path& m : {cut_model, junk, store, bad / "absent.h5"}) {
    const RunResult p = run("kdes_predict", {"--model", m.string(), frame});
    EXPECT_EQ(p.exit_code, 2) << m << ": " << p.output;
    expectNamed(p, m.string(), "kdes_predict, bad model");
  }

  // A store holding a descriptor this kdes does not know (written by another version).
  const fs::path foreign_dir = bad / "foreign-store";
  fs::create_directories(foreign_dir);
  {
    ModelArchive a = ModelArchive::load(store.string());
    const auto& e = a.matrixEntry("features/size", ModelArchive::EntryKind::MatrixF32, -1, -1);
    a.putMatrixRowMajor("features/mystery", e.shape[0], e.shape[1], e.f32);
    a.save((foreign_dir / "features.h5").string());
  }
  const RunResult foreign = run("kdes_train", {foreign_dir.string(), "--protocol", "instance-lso"});
  EXPECT_EQ(foreign.exit_code, 2) << foreign.output;
  expectNamed(foreign, (foreign_dir / "features.h5").string(), "kdes_train, unknown descriptor in the store");
  EXPECT_NE(foreign.output.find("mystery"), std::string::npos) << foreign.output;

  // PCD clouds: all points NaN, garbage, and a missing file; next to a good frame.
  const fs::path nan_pcd = bad / "box_1_1_1.pcd", junk_pcd = bad / "junk.pcd";
  {
    std::ofstream f(nan_pcd);
    f << "# .PCD v0.7\nVERSION 0.7\nFIELDS x y z rgb\nSIZE 4 4 4 4\nTYPE F F F F\nCOUNT 1 1 1 1\n"
         "WIDTH 100\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS 100\nDATA ascii\n";
    for (int i = 0; i < 100; ++i) f << "nan nan nan 0\n";
  }
  writeBytes(junk_pcd, "# .PCD v0.7\nFIELDS x y z\nDATA binary\n\x01\x02");
  for (const fs::path& c : {nan_pcd, junk_pcd, bad / "absent.pcd"}) {
    const RunResult p = run("kdes_predict", {"--model", model.string(), c.string(), frame});
    EXPECT_EQ(p.exit_code, 3) << c << ": " << p.output;
    expectNamed(p, c.stem().string(), "kdes_predict, bad cloud");
    EXPECT_NE(p.output.find("box_1_1_1 "), std::string::npos) << "the good frame should still be classified";
  }
}

// Config files (JSON and YAML) that cannot be used: an input error (exit 2) naming the file
// and the problem, before anything is written.
TEST_F(BadInputTest, BadConfigFilesAreNamedAndWriteNothing) {
  const fs::path dir = bad_root_ / "config";
  fs::create_directories(dir);
  struct Case {
    const char* name;
    const char* text;
    const char* problem;
  };
  const std::vector<Case> cases = {
      {"typo.json", R"({"codebook":{"wordz":20}})", "unknown key codebook.wordz"},
      {"syntax.json", R"({"codebook":{"words":20})", "not valid JSON"},
      {"float.yaml", "codebook:\n  words: 2.5\n", "codebook.words: value 2.5 is not an integer"},
      {"typo.yml", "codebook:\n  wordz: 20\n", "unknown key codebook.wordz"},
      {"syntax.yaml", "codebook: [1, 2\n", "not valid YAML"},
      {"alias.yaml", "a: &x 1\nb: *x\n", "not valid YAML: anchors (&name) are not supported (line 1)"},
      {"absent.yaml", nullptr, "cannot open config file"},
  };
  for (const Case& c : cases) {
    const fs::path cfg = dir / c.name;
    if (c.text) std::ofstream(cfg) << c.text;
    const fs::path out = dir / (std::string("out-") + c.name);
    const RunResult r = run("kdes_extract", {src_.string(), "-o", out.string(), "--descriptors", "size", "--instance",
                                             "box_1", "--config", cfg.string()});
    EXPECT_EQ(r.exit_code, 2) << c.name << ": " << r.output;
    expectNamed(r, cfg.string(), c.name);
    EXPECT_NE(r.output.find(c.problem), std::string::npos) << c.name << ": " << r.output;
    EXPECT_FALSE(fs::exists(out / "features.h5")) << c.name;
  }
  // The same settings as a good YAML file are accepted.
  const fs::path good_yaml = dir / "good.yaml";
  std::ofstream(good_yaml) << "codebook:\n  words: 20\n  max_frames: 30\n";
  const RunResult ok = run("kdes_extract", {src_.string(), "-o", (dir / "out-good").string(), "--descriptors", "size",
                                            "--instance", "box_1", "--config", good_yaml.string()});
  EXPECT_EQ(ok.exit_code, 0) << ok.output;
  EXPECT_TRUE(fs::exists(dir / "out-good" / "features.h5"));
}

}  // namespace
