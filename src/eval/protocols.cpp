#include "kdes/eval/protocols.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <set>
#include <stdexcept>

#include "kdes/core/sampling.h"

namespace kdes::eval {
namespace {

// A random permutation of 0..n-1 from a seeded generator (Fisher-Yates).
std::vector<int> permutation(int n, core::SeededRng& rng) {
  std::vector<int> p(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) p[i] = i;
  for (int i = n - 1; i > 0; --i) std::swap(p[i], p[static_cast<int>(rng.below(static_cast<std::uint64_t>(i) + 1))]);
  return p;
}

// category -> its instance names, in natural order of appearance.
std::map<std::string, std::vector<std::string>> instancesByCategory(const std::vector<frames::FrameId>& frames) {
  std::map<std::string, std::vector<std::string>> out;
  for (const auto& f : frames) {
    auto& v = out[f.category];
    if (std::find(v.begin(), v.end(), f.instanceName()) == v.end()) v.push_back(f.instanceName());
  }
  return out;
}

Split categorySplit(const std::vector<frames::FrameId>& frames, const std::vector<std::string>& categories,
                    const std::map<std::string, std::vector<std::string>>& by_cat, core::SeededRng& rng) {
  std::set<std::string> held_out;
  const std::set<std::string> wanted(categories.begin(), categories.end());
  for (const auto& c : categories) {
    const auto& inst = by_cat.at(c);
    held_out.insert(inst[rng.below(inst.size())]);
  }
  Split s;
  for (int i = 0; i < static_cast<int>(frames.size()); ++i) {
    if (!wanted.count(frames[i].category)) continue;
    (held_out.count(frames[i].instanceName()) ? s.test : s.train).push_back(i);
  }
  return s;
}

}  // namespace

Protocol parseProtocol(const std::string& name) {
  if (name == "instance-lso") return Protocol::InstanceLSO;
  if (name == "instance-acf") return Protocol::InstanceACF;
  if (name == "category") return Protocol::Category;
  if (name == "category-subsampled") return Protocol::CategorySubsampled;
  throw std::invalid_argument("unknown protocol \"" + name +
                              "\" (expected instance-lso, instance-acf, category, category-subsampled)");
}

std::string protocolName(Protocol p) {
  switch (p) {
    case Protocol::InstanceLSO: return "instance-lso";
    case Protocol::InstanceACF: return "instance-acf";
    case Protocol::Category: return "category";
    case Protocol::CategorySubsampled: return "category-subsampled";
  }
  return "?";
}

LabelKind parseLabelKind(const std::string& name) {
  if (name == "category") return LabelKind::Category;
  if (name == "instance") return LabelKind::Instance;
  throw std::invalid_argument("unknown label \"" + name + "\" (expected category or instance)");
}

std::string labelKindName(LabelKind k) { return k == LabelKind::Category ? "category" : "instance"; }

LabelKind protocolLabel(Protocol p) {
  return (p == Protocol::InstanceLSO || p == Protocol::InstanceACF) ? LabelKind::Instance : LabelKind::Category;
}

std::string labelOf(const frames::FrameId& id, LabelKind kind) {
  return kind == LabelKind::Category ? id.category : id.instanceName();
}

std::vector<Split> makeSplits(const std::vector<frames::FrameId>& frames, Protocol protocol, const ProtocolOptions& opt) {
  if (frames.empty()) throw std::invalid_argument("no frames to split");
  const int trials = std::max(1, opt.trials);
  std::vector<Split> out;
  switch (protocol) {
    case Protocol::InstanceLSO: {
      Split s;
      s.name = "instance-lso";
      std::set<std::string> train_inst, test_inst;
      for (int i = 0; i < static_cast<int>(frames.size()); ++i) {
        const int v = frames[i].video;
        if (v == 1 || v == 4) {
          s.train.push_back(i);
          train_inst.insert(frames[i].instanceName());
        } else if (v == 2) {
          s.test.push_back(i);
          test_inst.insert(frames[i].instanceName());
        }
      }
      if (s.test.empty()) throw std::invalid_argument("instance-lso needs frames of video 2 (the test video); none found");
      if (s.train.empty()) throw std::invalid_argument("instance-lso needs frames of videos 1 and 4 (training); none found");
      for (const auto& t : test_inst)
        if (!train_inst.count(t)) s.excluded.push_back(t + ": no training frames (videos 1, 4); its test frames count as errors");
      out.push_back(s);
      break;
    }
    case Protocol::InstanceACF: {
      // Sequence = (instance, video, third). Thirds by position within the video.
      std::map<std::string, std::vector<int>> by_video;  // "inst#video" -> frame indices in order
      for (int i = 0; i < static_cast<int>(frames.size()); ++i)
        by_video[frames[i].instanceName() + "#" + std::to_string(frames[i].video)].push_back(i);
      std::map<std::string, std::vector<std::vector<int>>> seqs;  // instance -> sequences
      for (auto& [key, idx] : by_video) {
        std::sort(idx.begin(), idx.end(), [&](int a, int b) { return frames[a].frame < frames[b].frame; });
        const std::string inst = key.substr(0, key.find('#'));
        const std::size_t n = idx.size();
        for (int t = 0; t < 3; ++t) {
          std::vector<int> part(idx.begin() + static_cast<long>(n * t / 3), idx.begin() + static_cast<long>(n * (t + 1) / 3));
          if (!part.empty()) seqs[inst].push_back(part);
        }
      }
      for (int trial = 0; trial < trials; ++trial) {
        Split s;
        s.seed = core::deriveSeed(opt.seed, static_cast<std::uint64_t>(trial));
        s.name = "instance-acf trial " + std::to_string(trial + 1);
        core::SeededRng rng(s.seed);
        for (const auto& [inst, list] : seqs) {
          const int m = static_cast<int>(list.size());
          if (m < 2) {
            if (trial == 0) s.excluded.push_back(inst + ": fewer than 2 sequences");
            continue;
          }
          // 2 of 9 sequences test (scaled: round(2m/9), at least 1, at most m-1).
          const int n_test = std::clamp(static_cast<int>(std::lround(2.0 * m / 9.0)), 1, m - 1);
          const auto perm = permutation(m, rng);
          for (int k = 0; k < m; ++k) {
            auto& dst = k < n_test ? s.test : s.train;
            dst.insert(dst.end(), list[perm[k]].begin(), list[perm[k]].end());
          }
        }
        std::sort(s.train.begin(), s.train.end());
        std::sort(s.test.begin(), s.test.end());
        if (s.test.empty() || s.train.empty())
          throw std::invalid_argument("instance-acf needs instances with at least 2 frame sequences");
        out.push_back(s);
      }
      break;
    }
    case Protocol::Category:
    case Protocol::CategorySubsampled: {
      const auto by_cat = instancesByCategory(frames);
      std::vector<std::string> usable, excluded;
      for (const auto& [c, inst] : by_cat) {
        if (inst.size() >= 2) usable.push_back(c);
        else excluded.push_back(c + ": only one instance (" + inst.front() + "), cannot be held out");
      }
      if (usable.size() < 2)
        throw std::invalid_argument("category recognition needs at least 2 categories with 2 or more instances; found " +
                                    std::to_string(usable.size()));
      if (protocol == Protocol::Category) {
        for (int trial = 0; trial < trials; ++trial) {
          const std::uint64_t seed = core::deriveSeed(opt.seed, static_cast<std::uint64_t>(trial));
          core::SeededRng rng(seed);
          Split s = categorySplit(frames, usable, by_cat, rng);
          s.seed = seed;
          s.name = "category trial " + std::to_string(trial + 1);
          s.num_categories = static_cast<int>(usable.size());
          if (trial == 0) s.excluded = excluded;
          out.push_back(s);
        }
      } else {
        const int N = opt.max_categories > 0 ? std::min<int>(opt.max_categories, static_cast<int>(usable.size()))
                                             : static_cast<int>(usable.size());
        for (int n = 2; n <= N; ++n) {
          for (int trial = 0; trial < trials; ++trial) {
            const std::uint64_t seed = core::deriveSeed(opt.seed, static_cast<std::uint64_t>(n) * 1000003ULL + trial);
            core::SeededRng rng(seed);
            const auto perm = permutation(static_cast<int>(usable.size()), rng);
            std::vector<std::string> chosen;
            for (int k = 0; k < n; ++k) chosen.push_back(usable[perm[k]]);
            Split s = categorySplit(frames, chosen, by_cat, rng);
            s.seed = seed;
            s.num_categories = n;
            s.name = "category-subsampled n=" + std::to_string(n) + " trial " + std::to_string(trial + 1);
            if (n == 2 && trial == 0) s.excluded = excluded;
            out.push_back(s);
          }
        }
      }
      break;
    }
  }
  return out;
}

std::vector<int> validationGroups(const std::vector<frames::FrameId>& frames, LabelKind label, int folds) {
  if (folds < 2) throw std::invalid_argument("validationGroups: at least two folds");
  std::vector<int> g;
  g.reserve(frames.size());
  if (label == LabelKind::Instance) {
    for (const auto& f : frames) g.push_back(f.video);
    return g;
  }
  std::map<std::string, std::set<int>> instances;  // category -> its instance numbers (ascending)
  for (const auto& f : frames) instances[f.category].insert(f.instance);
  for (const auto& f : frames) {
    const auto& s = instances.at(f.category);
    g.push_back(static_cast<int>(std::distance(s.begin(), s.find(f.instance))) % folds);
  }
  return g;
}

}  // namespace kdes::eval
