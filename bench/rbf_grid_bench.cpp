// The covariance descriptor's classifier at the scale of a category trial of the full
// RGB-D Object Dataset (about 34,000 training frames of 51 categories, 300 instances):
//
//   BM_RbfGridFull/N         the plain (C, gamma) grid search, libsvm with 5-fold
//                            cross-validation over the default 4 x 4 grid on all N frames,
//                            one thread (what ObjectClassifier did at any N before
//                            rbf_grid_frames); run at 1k-8k frames to fit its growth.
//   BM_RbfFinalFit/N         one libsvm training on all N frames at a fixed (C, gamma).
//   BM_RbfClassifierFit/N/T  ObjectClassifier::fit on the covariance block as kdes_train
//                            runs it (standardise, grid on a stratified subsample of
//                            rbf_grid_frames = 4000, train on all N), T threads.
//
// Features: synthetic covariance-like vectors, 253 dimensions (the 22 x 22 log-Euclidean
// covariance's upper triangle), 51 categories of 6 instances (categories 46-51: 5),
// value = A (category mean + instance offset + frame noise) + isotropic noise, with a
// 12-dimensional latent space mapped by a fixed random 253 x 12 matrix A: correlated
// dimensions of a low effective rank, as real covariance descriptors have, and classes that
// overlap (cross-validated accuracy about 0.9 at 1,000-2,000 frames: easier than the real
// descriptor's 46-82 %, so fewer support vectors and, if anything, faster fits). Seeded:
// the same matrix on every run.
#include <benchmark/benchmark.h>

#include <random>
#include <string>

#include "kdes/learning/kernel_svm.h"
#include "kdes/pipeline/classifier.h"

namespace {

constexpr int kDim = 253, kLatent = 12, kCategories = 51, kInstances = 300;

struct Data {
  Eigen::MatrixXf X;
  std::vector<int> y;  // category 0..50
};

// Frame j belongs to instance j % 300; instances 0..269 are 45 categories x 6, 270..299
// 6 categories x 5.
int categoryOf(int instance) { return instance < 270 ? instance / 6 : 45 + (instance - 270) / 5; }

Data covarianceLike(int n) {
  std::mt19937 gen(20140917);
  std::normal_distribution<float> g(0.f, 1.f);
  Eigen::MatrixXf A(kDim, kLatent), cat(kLatent, kCategories), inst(kLatent, kInstances);
  for (Eigen::Index i = 0; i < A.size(); ++i) A(i) = g(gen) / std::sqrt(static_cast<float>(kLatent));
  for (Eigen::Index i = 0; i < cat.size(); ++i) cat(i) = g(gen);
  for (Eigen::Index i = 0; i < inst.size(); ++i) inst(i) = 0.6f * g(gen);
  Data d;
  d.X.resize(kDim, n);
  d.y.resize(static_cast<std::size_t>(n));
  Eigen::VectorXf z(kLatent);
  for (int j = 0; j < n; ++j) {
    const int i = j % kInstances, c = categoryOf(i);
    for (int r = 0; r < kLatent; ++r) z(r) = cat(r, c) + inst(r, i) + 0.6f * g(gen);
    d.X.col(j) = A * z;
    for (int r = 0; r < kDim; ++r) d.X(r, j) += 0.3f * g(gen);
    d.y[static_cast<std::size_t>(j)] = c;
  }
  return d;
}

// Standardised per dimension, as the classifier does for a covariance block.
Eigen::MatrixXf standardised(const Eigen::MatrixXf& X) {
  const Eigen::VectorXf mean = X.rowwise().mean();
  Eigen::MatrixXf Y = X.colwise() - mean;
  const Eigen::VectorXf sd = (Y.array().square().rowwise().sum() / static_cast<float>(X.cols())).sqrt();
  for (Eigen::Index r = 0; r < Y.rows(); ++r) Y.row(r) /= sd(r);
  return Y;
}

void BM_RbfGridFull(benchmark::State& state) {
  const Data d = covarianceLike(static_cast<int>(state.range(0)));
  const Eigen::MatrixXf D = standardised(d.X);
  const kdes::pipeline::ClassifierParams cp;  // the classifier's grid, folds and seed
  kdes::learning::GridSearchResult r;
  for (auto _ : state) {
    r = kdes::learning::crossValidateGrid(D, d.y, cp.kernel, cp.Cs, cp.gammas, cp.folds, cp.seed, 1);
    benchmark::DoNotOptimize(r.best_accuracy);
  }
  state.counters["cv_accuracy"] = r.best_accuracy;
  state.counters["C"] = r.best_C;
  state.counters["gamma"] = r.best_gamma;
  state.SetLabel(std::to_string(state.range(0)) + " x 253, 51 classes, 4 x 4 grid, 5 folds, 1 thread");
}
BENCHMARK(BM_RbfGridFull)->Arg(1000)->Arg(2000)->Arg(4000)->Arg(8000)->Unit(benchmark::kSecond)->Iterations(1);

void BM_RbfFinalFit(benchmark::State& state) {
  const Data d = covarianceLike(static_cast<int>(state.range(0)));
  const Eigen::MatrixXf D = standardised(d.X);
  kdes::learning::KernelSVMParams p;
  p.C = 10;
  p.gamma = 0.01;
  long sv = 0;
  for (auto _ : state) {
    kdes::learning::KernelSVM svm(p);
    svm.fit(D, d.y);
    sv = svm.model().support_vectors.cols();
  }
  state.counters["support_vectors"] = static_cast<double>(sv);
  state.SetLabel(std::to_string(state.range(0)) + " x 253, 51 classes, C 10, gamma 0.01");
}
BENCHMARK(BM_RbfFinalFit)->Arg(4000)->Arg(34000)->Unit(benchmark::kSecond)->Iterations(1);

void BM_RbfClassifierFit(benchmark::State& state) {
  const Data d = covarianceLike(static_cast<int>(state.range(0)));
  kdes::pipeline::FeatureSet X;
  X["covariance"] = d.X;
  std::vector<std::string> labels;
  for (int c : d.y) labels.push_back("c" + std::to_string(c + 1));
  kdes::pipeline::ClassifierParams cp;  // rbf_grid_frames 4000
  cp.threads = static_cast<int>(state.range(1));
  std::string note;
  for (auto _ : state) {
    kdes::pipeline::ObjectClassifier c(cp);
    c.fit(X, {"covariance"}, labels);
    note = c.notes().empty() ? "" : c.notes().front();
  }
  state.SetLabel(note);
}
BENCHMARK(BM_RbfClassifierFit)
    ->Args({34000, 1})
    ->Args({34000, 2})
    ->Unit(benchmark::kSecond)
    ->Iterations(1)
    ->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
