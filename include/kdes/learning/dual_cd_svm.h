#pragma once
// L2-regularised L1- or L2-loss linear SVM by dual coordinate descent (Hsieh, Chang, Lin,
// Keerthi, Sundararajan, ICML 2008), the algorithm of liblinear's -s 1 (L2 loss, the
// package's classifier) and -s 3 (hinge loss), trained on a float32 matrix IN PLACE: the
// samples are columns of a dim x M Eigen matrix (column-major, so each sample is
// contiguous), read where they are through a list of column indices; no copy of the
// features is made. Dot products and updates widen float to double (core/dense_dot.h,
// AVX2 where available); the weights are double, as in liblinear.
//
// For every binary problem (labels y_i = +-1):
//   min_w  1/2 ||w||^2 + C sum_i loss(1 - y_i w . x_i),   loss(t) = max(0, t)^2 (L2) or max(0, t)
// solved in the dual  min_a 1/2 a^T (Q + D) a - e^T a,  0 <= a_i <= U,
// Q_ij = y_i y_j x_i . x_j, D = 1/(2C), U = inf (L2 loss) or D = 0, U = C (hinge).
// As liblinear 2.3's solve_l2r_l1l2_svc: each outer iteration visits the active samples
// in a fresh random order; a sample whose projected gradient shows it will stay at a bound
// (gradient beyond last iteration's PG extremes) is shrunk from the active set; stop when
// max PG - min PG <= eps over the active set, and then only if no sample was shrunk
// (otherwise every sample becomes active again and iterations go on), or after max_iter
// (1000) iterations. The update of a_i is the clipped Newton step, skipped when
// |PG| <= 1e-12. Bias (bias >= 0): an extra feature of constant value `bias`.
//
// Several classes: one-vs-rest, class c against the rest for every c (K > 2), or a single
// problem with class 0 as +1 (K == 2), as liblinear does.
//
// The random order (DualCDParams::order):
//   Liblinear (default)  liblinear's own: the samples grouped by class in label order (as
//            its train() permutes them), the classes solved one after another, and every
//            shuffle drawn from one stream of the C library's rand() after srand(seed)
//            (glibc's additive generator, reimplemented here: GlibcRand, tested against
//            std::rand). The path is liblinear's; the result differs from it only by the
//            rounding of the dot products (float x double with 4-lane sums here, a
//            sequential double sum in liblinear), which can tip a near-tie shrinking
//            decision, so weights agree to the stopping tolerance and usually far closer.
//   PerClass  class c draws from its own core::SeededRng(core::deriveSeed(seed, c)), so the
//            classes are solved in parallel (OpenMP, `threads`), identical for any thread
//            count; not liblinear's path (its one rand() stream runs through the classes in
//            turn, so class c's orders depend on how many iterations classes 0..c-1 took,
//            which forbids solving them at once). Both stop within eps of the same unique
//            optimum (the primal is strictly convex).
#include <Eigen/Core>
#include <cstdint>
#include <vector>

namespace kdes::learning {

/// \brief glibc's rand() after srand(seed) (the TYPE_3 additive feedback generator, degree 31,
/// separation 3, seeded by the Park-Miller recurrence and 310 discarded outputs).
class GlibcRand {
 public:
  explicit GlibcRand(unsigned seed);
  /// \brief The next value, in [0, 2^31).
  int operator()();

 private:
  std::int32_t state_[31];
  int f_ = 3, r_ = 0;
};

/// \brief How the random visiting orders are drawn (see the header comment).
enum class DualCDOrder { Liblinear, PerClass };

/// \brief Configuration of trainDualCD (liblinear's options of -s 1 / -s 3).
struct DualCDParams {
  double C = 10;           ///< liblinear -c
  double eps = 0.1;        ///< liblinear -e (its default for -s 1 and -s 3)
  bool hinge = false;      ///< false: L2 loss (-s 1); true: L1 loss (-s 3)
  double bias = -1;        ///< < 0: no bias term; >= 0: an extra constant feature
  int max_iter = 1000;     ///< liblinear 2.3's limit
  std::uint64_t seed = 1;  ///< the random orders (see above); Liblinear: srand's seed
  DualCDOrder order = DualCDOrder::Liblinear;
  int threads = 0;         ///< PerClass: classes solved at once (0 = OpenMP's default)
};

/// \brief How one binary problem went (one entry per column of W).
struct DualCDStats {
  int iterations = 0;
  double objective = 0;  ///< the dual objective, as liblinear prints it ("Objective value")
  int support_vectors = 0;
  bool converged = true;
};

/// \brief Trains one-vs-rest L2-regularised linear SVMs by dual coordinate descent.
/// \param X        dim x M float features, read in place (no copy); must stay alive and
///                 unchanged during the call.
/// \param columns  the samples: X.col(columns[i]) is sample i.
/// \param y        class of sample i, in [0, K).
/// \param K        number of classes, >= 2.
/// \param params   C, eps, loss, bias, iteration limit, seed, order, threads.
/// \param stats    optional; receives one entry per column of W.
/// \return W, (dim + 1 if bias) x nr_w with nr_w = 1 for K == 2 (class 0 positive) and K
///         otherwise (column c: class c against the rest); the decision value of column c
///         is W.col(c) . [x; bias].
/// \throws std::invalid_argument for bad sizes, a column index or class out of range,
///         C <= 0, eps <= 0, max_iter < 1 or K < 2.
Eigen::MatrixXd trainDualCD(const Eigen::MatrixXf& X, const std::vector<Eigen::Index>& columns,
                            const std::vector<int>& y, int K, const DualCDParams& params,
                            std::vector<DualCDStats>* stats = nullptr);

}  // namespace kdes::learning
