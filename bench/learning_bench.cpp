// liblinear training on 5000 x 14000 dense features (the size of 5000 frames of one
// 1000-word EMK descriptor): our LinearSVM::fit (dense -> sparse nodes + train) against
// liblinear's train() alone on prebuilt nodes, and against the text-file route of
// liblinear-train (1000 x 14000, the file written once outside the timing); and the
// in-place dual coordinate descent (LinearSVM's InPlace implementation, the same problem
// and stopping rule on the float matrix where it is) on 1 and 2 threads.
#include <benchmark/benchmark.h>
#include <linear.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <random>
#include <string>

#include "kdes/learning/linear_svm.h"

namespace {

constexpr int kDim = 14000, kClasses = 10;

// Class means N(0, 0.05^2) per feature plus unit noise: separable in 14000 dims, like
// pooled features of distinct instances.
void synthetic(int n, unsigned seed, Eigen::MatrixXf& X, std::vector<int>& y) {
  std::mt19937 cg(7);
  std::normal_distribution<float> g(0.f, 1.f);
  Eigen::MatrixXf means(kDim, kClasses);
  for (int i = 0; i < means.size(); ++i) means(i) = 0.05f * g(cg);
  std::mt19937 gen(seed);
  X.resize(kDim, n);
  y.resize(static_cast<std::size_t>(n));
  for (int j = 0; j < n; ++j) {
    y[j] = j % kClasses;
    for (int r = 0; r < kDim; ++r) X(r, j) = means(r, y[j]) + g(gen);
  }
}

void BM_LinearSVMFit(benchmark::State& state) {
  Eigen::MatrixXf X;
  std::vector<int> y;
  synthetic(static_cast<int>(state.range(0)), 1, X, y);
  kdes::learning::LinearSVMParams p;  // -s 1 -c 10, no bias, through liblinear
  p.implementation = kdes::learning::LinearImplementation::Liblinear;
  for (auto _ : state) {
    kdes::learning::LinearSVM svm(p);
    benchmark::DoNotOptimize(svm.fit(X, y));
  }
  state.SetLabel(std::to_string(state.range(0)) + " x 14000, 10 classes, -s 1 -c 10, liblinear");
}
BENCHMARK(BM_LinearSVMFit)->Arg(5000)->Arg(1000)->Unit(benchmark::kSecond)->Iterations(1);

void BM_InPlaceFit(benchmark::State& state) {
  Eigen::MatrixXf X;
  std::vector<int> y;
  synthetic(static_cast<int>(state.range(0)), 1, X, y);
  kdes::learning::LinearSVMParams p;
  // threads 0: InPlace (liblinear's orders, one class after another); else InPlaceParallel.
  p.implementation = state.range(1) == 0 ? kdes::learning::LinearImplementation::InPlace
                                         : kdes::learning::LinearImplementation::InPlaceParallel;
  p.threads = static_cast<int>(state.range(1));
  for (auto _ : state) {
    kdes::learning::LinearSVM svm(p);
    benchmark::DoNotOptimize(svm.fit(X, y));
  }
  state.SetLabel(std::to_string(state.range(0)) + " x 14000, 10 classes, " +
                 (state.range(1) == 0 ? std::string("in-place")
                                      : "in-place-parallel, " + std::to_string(state.range(1)) + " thread(s)"));
}
BENCHMARK(BM_InPlaceFit)->Args({5000, 0})->Args({5000, 1})->Args({5000, 2})->Args({1000, 0})->Unit(benchmark::kSecond)->Iterations(1)->UseRealTime();

// Baseline 1: liblinear's train() on nodes built outside the timing (what any wrapper must call).
void BM_LiblinearTrainOnly(benchmark::State& state) {
  Eigen::MatrixXf X;
  std::vector<int> y;
  const int n = static_cast<int>(state.range(0));
  synthetic(n, 1, X, y);
  std::vector<feature_node> nodes;
  nodes.reserve(static_cast<std::size_t>(n) * (kDim + 1));
  std::vector<feature_node*> rows(static_cast<std::size_t>(n));
  for (int j = 0; j < n; ++j) {
    const std::size_t start = nodes.size();
    for (int r = 0; r < kDim; ++r)
      if (X(r, j) != 0.f) nodes.push_back({r + 1, static_cast<double>(X(r, j))});
    nodes.push_back({-1, 0.0});
    rows[j] = nodes.data() + start;
  }
  X.resize(0, 0);
  std::vector<double> yd(y.begin(), y.end());
  problem prob{n, kDim, yd.data(), rows.data(), -1};
  parameter param{};
  param.solver_type = L2R_L2LOSS_SVC_DUAL;
  param.eps = 0.1;
  param.C = 10;
  param.p = 0.1;
  set_print_string_function([](const char*) {});
  for (auto _ : state) {
    std::srand(1);
    model* m = train(&prob, &param);
    benchmark::DoNotOptimize(m);
    free_and_destroy_model(&m);
  }
}
BENCHMARK(BM_LiblinearTrainOnly)->Arg(5000)->Arg(1000)->Unit(benchmark::kSecond)->Iterations(1);

// Baseline 2: liblinear-train on a libsvm-format text file (parsing included), 1000 x 14000.
void BM_LiblinearTrainTool(benchmark::State& state) {
  if (!std::filesystem::exists("/usr/bin/liblinear-train")) {
    state.SkipWithError("liblinear-train not installed");
    return;
  }
  Eigen::MatrixXf X;
  std::vector<int> y;
  synthetic(1000, 1, X, y);
  const auto dir = std::filesystem::temp_directory_path() /
                   ("kdes_bench_learning_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const std::string data = (dir / "train.txt").string(), model_path = (dir / "model.txt").string();
  {
    std::FILE* f = std::fopen(data.c_str(), "w");
    for (int j = 0; j < X.cols(); ++j) {
      std::fprintf(f, "%d", y[j]);
      for (int r = 0; r < kDim; ++r)
        std::fprintf(f, " %d:%.9g", r + 1, static_cast<double>(X(r, j)));
      std::fputc('\n', f);
    }
    std::fclose(f);
  }
  const std::string cmd = "liblinear-train -q -s 1 -c 10 " + data + " " + model_path;
  for (auto _ : state) {
    if (std::system(cmd.c_str()) != 0) state.SkipWithError("liblinear-train failed");
  }
  std::filesystem::remove_all(dir);
}
BENCHMARK(BM_LiblinearTrainTool)->Unit(benchmark::kSecond)->Iterations(1)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
