// Writes a feature store of the shape of the papers' experiments on the full RGB-D Object
// Dataset (every 5th frame: 41,877 frames of 300 instances in 51 categories, videos 1, 2
// and 4), in the real layout (pipeline::FeatureStore, read by kdes_train unchanged), with
// the five descriptors of `--descriptors depth`, 14,000 floats each (1000 words x 14
// pyramid cells), as kdes_extract writes them. Streamed row block by row block
// (io::ModelArchiveWriter), so writing needs little memory whatever the size.
//
//   bench_scale_store OUT.h5 [FRAMES [DIM [DESCRIPTORS]]]
//     defaults: 41877 14000 depth-gradient,depth-lbp,size,spin,kpca
//
// The features are drawn so the problem is learnable, and not trivially: value
// max(0, category pattern + instance pattern + noise), where a category pattern is
// non-zero (0.2) on a random 3 % of the dimensions, an instance pattern (0.4) on another
// 3 %, and the noise is uniform on [-0.5, 1] for every value; then kdes_train applies the
// power transform and block normalisation as to real EMK features. Every value comes from
// a SplitMix64 stream seeded by (descriptor, frame): the file is the same on every run.
//
// Frame names: category "c01".."c51" (45 categories of 6 instances, 6 of 5), frames
// numbered per instance and video; videos 1, 2, 4 take the frames of an instance in thirds.
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <iostream>
#include <string>
#include <vector>

#include "kdes/core/sampling.h"
#include "kdes/io/model_archive.h"
#include "kdes/io/model_archive_writer.h"
#include "kdes/pipeline/config.h"
#include "kdes/pipeline/descriptor_set.h"
#include "kdes/pipeline/feature_store.h"

using namespace kdes;

namespace {

constexpr int kCategories = 51, kInstances = 300;
constexpr float kCategoryAmp = 0.2f, kInstanceAmp = 0.4f;

struct Layout {
  std::vector<frames::FrameId> frames;
  std::vector<int> category, instance;  // per frame, 0-based
};

Layout layout(long n) {
  // Instances per category: 300 = 45 x 6 + 6 x 5.
  std::vector<int> cat_of_instance;
  for (int c = 0; c < kCategories; ++c)
    for (int k = 0; k < (c < 45 ? 6 : 5); ++k) cat_of_instance.push_back(c);
  Layout L;
  const long per = n / kInstances, extra = n % kInstances;
  std::vector<int> within(kCategories, 0);
  for (int i = 0; i < kInstances; ++i) {
    const int c = cat_of_instance[static_cast<std::size_t>(i)];
    const int inst_number = ++within[static_cast<std::size_t>(c)];
    const long count = per + (i < extra ? 1 : 0);
    char cname[16];
    std::snprintf(cname, sizeof cname, "c%02d", c + 1);
    for (long f = 0; f < count; ++f) {
      const int third = static_cast<int>(3 * f / count);
      const int video = third == 0 ? 1 : third == 1 ? 2 : 4;
      L.frames.push_back({cname, inst_number, video, static_cast<int>(f + 1)});
      L.category.push_back(c);
      L.instance.push_back(i);
    }
  }
  return L;
}

// Which of `dim` dimensions a pattern marks (3 %), from its own seed.
std::vector<char> pattern(std::size_t dim, std::uint64_t seed) {
  core::SeededRng r(seed);
  std::vector<char> on(dim, 0);
  for (std::size_t k = 0; k < dim; ++k) on[k] = r.uniform() < 0.03;
  return on;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2 || argc > 5) {
    std::cerr << "usage: bench_scale_store OUT.h5 [FRAMES [DIM [DESCRIPTORS]]]\n";
    return 1;
  }
  const std::string out = argv[1];
  const long n = argc > 2 ? std::stol(argv[2]) : 41877;
  const std::size_t dim = argc > 3 ? std::stoul(argv[3]) : 14000;
  const std::string descs = argc > 4 ? argv[4] : "depth-gradient,depth-lbp,size,spin,kpca";
  const auto types = pipeline::parseDescriptorList(descs);
  if (n < kInstances) {
    std::cerr << "need at least " << kInstances << " frames\n";
    return 1;
  }
  const auto t0 = std::chrono::steady_clock::now();
  const Layout L = layout(n);
  pipeline::FeatureStore meta;
  meta.frames = L.frames;
  meta.config = {{"descriptors", pipeline::joinDescriptorNames(types)},
                 {"config", pipeline::toJson(pipeline::PipelineConfig())},
                 {"synthetic", "bench_scale_store: learnable patterns, not real features"}};
  io::ModelArchiveWriter writer(out);
  {
    io::ModelArchive small;
    meta.putMetadata(small);
    writer.put(small);
  }
  for (auto t : types)
    writer.declareMatrix("features/" + pipeline::descriptorName(t), io::ModelArchive::EntryKind::MatrixF32,
                         static_cast<std::size_t>(n), dim);
  writer.open();
  constexpr long kBlock = 1024;
  std::vector<float> rows(static_cast<std::size_t>(kBlock) * dim);
  for (std::size_t d = 0; d < types.size(); ++d) {
    const std::string name = pipeline::descriptorName(types[d]);
    std::vector<std::vector<char>> cat_pat, inst_pat;
    for (int c = 0; c < kCategories; ++c) cat_pat.push_back(pattern(dim, core::deriveSeed(1000 + d, c)));
    for (int i = 0; i < kInstances; ++i) inst_pat.push_back(pattern(dim, core::deriveSeed(2000 + d, i)));
    for (long first = 0; first < n; first += kBlock) {
      const long len = std::min(kBlock, n - first);
#pragma omp parallel for schedule(static)
      for (long k = 0; k < len; ++k) {
        const long f = first + k;
        const auto& cp = cat_pat[static_cast<std::size_t>(L.category[static_cast<std::size_t>(f)])];
        const auto& ip = inst_pat[static_cast<std::size_t>(L.instance[static_cast<std::size_t>(f)])];
        core::SeededRng r(core::deriveSeed(3000 + d, static_cast<std::uint64_t>(f)));
        float* row = rows.data() + static_cast<std::size_t>(k) * dim;
        for (std::size_t j = 0; j < dim; ++j) {
          const float noise = static_cast<float>(r.next() >> 40) * (1.5f / 16777216.f) - 0.5f;
          const float v = kCategoryAmp * static_cast<float>(cp[j]) + kInstanceAmp * static_cast<float>(ip[j]) + noise;
          row[j] = v > 0 ? v : 0.f;
        }
      }
      writer.writeRows("features/" + name, static_cast<std::size_t>(first), static_cast<std::size_t>(len), rows.data());
    }
    std::cerr << name << " written\n";
  }
  writer.commit();
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::cerr << out << ": " << n << " frames, " << types.size() << " descriptors x " << dim << " floats ("
            << static_cast<double>(n) * static_cast<double>(dim) * 4.0 * static_cast<double>(types.size()) / 1e9
            << " GB of features) in " << s << " s\n";
  return 0;
}
