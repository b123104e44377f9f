#include "projection_plan.h"

#include "kdes/core/kernel_map.h"

#include <algorithm>
#include <cstring>
#include <map>
#include <stdexcept>
#include <string>

namespace kdes::image::detail {

namespace {

struct Split {
  Eigen::Index t, a, b;
};

Split split(Eigen::Index s, Eigen::Index nt, Eigen::Index na) { return {s % nt, (s / nt) % na, s / (nt * na)}; }

std::vector<int> digits(Eigen::Index t, const std::vector<int>& sizes) {
  std::vector<int> d(sizes.size());
  for (std::size_t k = 0; k < sizes.size(); ++k) {
    d[k] = static_cast<int>(t % sizes[k]);
    t /= sizes[k];
  }
  return d;
}

bool matchesKronecker(const core::KernelPCAProjection& P, const std::vector<int>& attr_sizes, Eigen::Index na,
                      Eigen::Index nb) {
  if (!P.kronecker) return false;
  std::vector<int> want = attr_sizes;
  want.push_back(static_cast<int>(na));
  want.push_back(static_cast<int>(nb));
  return P.kronecker->factorSizes() == want;
}

void checkSize(const core::KernelPCAProjection& P, Eigen::Index N) {
  if (P.E.cols() != N)
    throw std::invalid_argument("projection has " + std::to_string(P.E.cols()) + " columns, the basis has " +
                                std::to_string(N) + " elements");
}

// Index lists used by a support: unique t, a, b values and each element's compact row.
struct Compact {
  std::vector<Eigen::Index> ts, as, bs;
  std::vector<Eigen::Index> gather;
};

Compact compactSupport(const std::vector<Eigen::Index>& support, Eigen::Index nt, Eigen::Index na) {
  Compact c;
  for (Eigen::Index s : support) {
    const Split x = split(s, nt, na);
    c.ts.push_back(x.t), c.as.push_back(x.a), c.bs.push_back(x.b);
  }
  for (auto* v : {&c.ts, &c.as, &c.bs}) {
    std::sort(v->begin(), v->end());
    v->erase(std::unique(v->begin(), v->end()), v->end());
  }
  const auto pos = [](const std::vector<Eigen::Index>& v, Eigen::Index x) {
    return static_cast<Eigen::Index>(std::lower_bound(v.begin(), v.end(), x) - v.begin());
  };
  const Eigen::Index ntc = static_cast<Eigen::Index>(c.ts.size()), nac = static_cast<Eigen::Index>(c.as.size());
  for (Eigen::Index s : support) {
    const Split x = split(s, nt, na);
    c.gather.push_back(pos(c.ts, x.t) + ntc * (pos(c.as, x.a) + nac * pos(c.bs, x.b)));
  }
  return c;
}

Eigen::MatrixXf columns(const Eigen::MatrixXd& M, const std::vector<Eigen::Index>& cols) {
  Eigen::MatrixXf out(M.rows(), static_cast<Eigen::Index>(cols.size()));
  for (std::size_t k = 0; k < cols.size(); ++k) out.col(static_cast<Eigen::Index>(k)) = M.col(cols[k]).cast<float>();
  return out;
}

}  // namespace

FactorPlan makeFactorPlan(const core::KernelPCAProjection& P, const std::vector<int>& attr_sizes,
                          const Eigen::MatrixXd& Ky, const Eigen::MatrixXd& Kx) {
  Eigen::Index nt = 1;
  for (int n : attr_sizes) nt *= n;
  const Eigen::Index na = Ky.cols(), nb = Kx.cols();
  checkSize(P, nt * na * nb);
  FactorPlan plan;
  plan.dim = P.dim();
  plan.attr_sizes = attr_sizes;
  std::vector<Eigen::Index> support;
  Eigen::MatrixXd Ky_t = Ky, Kx_t = Kx;
  const std::size_t m = attr_sizes.size();
  if (matchesKronecker(P, attr_sizes, na, nb)) {
    const auto& ks = *P.kronecker;
    plan.structured = true;
    support = ks.support;
    plan.coefficients = ks.coefficients.cast<float>();
    for (std::size_t d = 0; d < m; ++d) plan.attr_transform.push_back(ks.factor_eigenvectors[d].transpose().cast<float>());
    Ky_t = Ky * ks.factor_eigenvectors[m];
    Kx_t = Kx * ks.factor_eigenvectors[m + 1];
  } else {
    support.resize(static_cast<std::size_t>(nt * na * nb));
    for (std::size_t s = 0; s < support.size(); ++s) support[s] = static_cast<Eigen::Index>(s);
    plan.coefficients = P.Ef;
    for (int n : attr_sizes) plan.attr_transform.push_back(Eigen::MatrixXf::Identity(n, n));
  }
  const Compact c = compactSupport(support, nt, na);
  plan.gather = c.gather;
  plan.attr_index.assign(m, {});
  for (Eigen::Index t : c.ts) {
    const std::vector<int> d = digits(t, attr_sizes);
    for (std::size_t k = 0; k < m; ++k) plan.attr_index[k].push_back(d[k]);
  }
  plan.Ky = columns(Ky_t, c.as);
  plan.Kx = columns(Kx_t, c.bs);
  // Sparse form of coefficients * maps(gather).
  if (!plan.structured) {
    plan.dense_product = true;
    return plan;
  }
  std::vector<Eigen::Index> used;
  for (int r = 0; r < plan.dim; ++r) {
    std::vector<Eigen::Index> nz;
    for (Eigen::Index k = 0; k < plan.coefficients.cols(); ++k)
      if (plan.coefficients(r, k) != 0.0f) nz.push_back(k);
    if (nz.size() == 1) {
      plan.single_row.push_back(r);
      plan.single_src.push_back(plan.gather[static_cast<std::size_t>(nz[0])]);
      plan.single_coef.push_back(plan.coefficients(r, nz[0]));
    } else {
      plan.mixed_row.push_back(r);
      used.insert(used.end(), nz.begin(), nz.end());
    }
  }
  std::sort(used.begin(), used.end());
  used.erase(std::unique(used.begin(), used.end()), used.end());
  plan.mixed_coef.resize(static_cast<Eigen::Index>(plan.mixed_row.size()), static_cast<Eigen::Index>(used.size()));
  for (std::size_t k = 0; k < used.size(); ++k) {
    plan.mixed_src.push_back(plan.gather[static_cast<std::size_t>(used[k])]);
    for (std::size_t i = 0; i < plan.mixed_row.size(); ++i)
      plan.mixed_coef(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(k)) =
          plan.coefficients(plan.mixed_row[i], used[k]);
  }
  return plan;
}

std::vector<Eigen::MatrixXf> transformFactors(const FactorPlan& plan, const std::vector<Eigen::MatrixXf>& raw,
                                              const Eigen::VectorXf& weights) {
  const std::size_t m = plan.attr_sizes.size();
  if (raw.size() != m) throw std::invalid_argument("attributeRows: wrong number of attribute factors");
  const Eigen::Index P = weights.size();
  std::vector<Eigen::MatrixXf> g(m);
  for (std::size_t d = 0; d < m; ++d) {
    if (raw[d].rows() != plan.attr_sizes[d] || raw[d].cols() != P)
      throw std::invalid_argument("attributeRows: attribute factor of the wrong size");
    g[d].noalias() = plan.attr_transform[d] * raw[d];
    if (d == 0) g[d] *= weights.asDiagonal();  // the pixel weight rides on the first factor
  }
  return g;
}

void attributeRows(const FactorPlan& plan, const std::vector<Eigen::MatrixXf>& raw, const Eigen::VectorXf& weights,
                   Eigen::MatrixXf& A) {
  const std::vector<Eigen::MatrixXf> g = transformFactors(plan, raw, weights);
  attributeRowsFrom(plan, g, 0, weights.size(), A);
}

void attributeRowsFrom(const FactorPlan& plan, const std::vector<Eigen::MatrixXf>& g, Eigen::Index z0,
                       Eigen::Index count, Eigen::MatrixXf& A) {
  A.resize(plan.attributeRows(), count);
  attributeRowsInto(plan, g, z0, count, A.data());
}

void attributeRowsInto(const FactorPlan& plan, const std::vector<Eigen::MatrixXf>& g, Eigen::Index z0,
                       Eigen::Index count, float* dst) {
  const std::size_t m = plan.attr_sizes.size();
  const int nr = plan.attributeRows();
  const int* i0 = plan.attr_index[0].data();
  const int n0 = plan.attr_sizes[0];
  if (m == 2) {  // gradient (fused single pass)
    const int* i1 = plan.attr_index[1].data();
    const int n1 = plan.attr_sizes[1];
    for (Eigen::Index z = 0; z < count; ++z) {
      float* out = dst + z * nr;
      const float* a = g[0].data() + (z0 + z) * n0;
      const float* b = g[1].data() + (z0 + z) * n1;
      for (int r = 0; r < nr; ++r) out[r] = a[i0[r]] * b[i1[r]];
    }
    return;
  }
  if (m == 3) {  // colour
    const int* i1 = plan.attr_index[1].data();
    const int* i2 = plan.attr_index[2].data();
    const int n1 = plan.attr_sizes[1], n2 = plan.attr_sizes[2];
    for (Eigen::Index z = 0; z < count; ++z) {
      float* out = dst + z * nr;
      const float* a = g[0].data() + (z0 + z) * n0;
      const float* b = g[1].data() + (z0 + z) * n1;
      const float* c = g[2].data() + (z0 + z) * n2;
      for (int r = 0; r < nr; ++r) out[r] = a[i0[r]] * b[i1[r]] * c[i2[r]];
    }
    return;
  }
  for (Eigen::Index z = 0; z < count; ++z) {
    float* out = dst + z * nr;
    const float* g0 = g[0].data() + (z0 + z) * n0;
    for (int r = 0; r < nr; ++r) out[r] = g0[i0[r]];
    for (std::size_t d = 1; d < m; ++d) {
      const float* gd = g[d].data() + (z0 + z) * plan.attr_sizes[d];
      const int* idx = plan.attr_index[d].data();
      for (int r = 0; r < nr; ++r) out[r] *= gd[idx[r]];
    }
  }
}

void tiledKernelMaps(const FactorPlan& plan, const std::vector<Eigen::MatrixXf>& g, int width, int height,
                     const std::vector<core::GridPatch>& patches, int patch_size, Eigen::MatrixXf& maps) {
  const Eigen::Index nr = plan.attributeRows();
  const Eigen::Index rows = nr * plan.Ky.cols() * plan.Kx.cols();
  maps.resize(rows, static_cast<Eigen::Index>(patches.size()));
  // Attribute rows of the current grid column's pixels (patch_size image columns); the
  // columns shared with the previous grid column are moved, not recomputed.
  Eigen::MatrixXf A(nr, static_cast<Eigen::Index>(patch_size) * height), tile;
  const Eigen::Index col = nr * height;  // floats per image column
  int prev_x = -1;
  std::size_t begin = 0;
  while (begin < patches.size()) {
    std::size_t end = begin;
    std::vector<core::GridPatch> column;
    while (end < patches.size() && patches[end].x == patches[begin].x) {
      core::GridPatch q = patches[end++];
      q.x = 0;
      column.push_back(q);
    }
    const int x0 = patches[begin].x;
    if (x0 < 0 || x0 + patch_size > width) throw std::invalid_argument("tiledKernelMaps: patch leaves the image");
    int keep = 0;
    if (prev_x >= 0 && x0 > prev_x && x0 < prev_x + patch_size) {
      keep = prev_x + patch_size - x0;
      std::memmove(A.data(), A.data() + (x0 - prev_x) * col, sizeof(float) * static_cast<std::size_t>(keep * col));
    }
    attributeRowsInto(plan, g, static_cast<Eigen::Index>(x0 + keep) * height,
                      static_cast<Eigen::Index>(patch_size - keep) * height, A.data() + keep * col);
    core::patchKernelMaps<float>(A, patch_size, height, column, patch_size, plan.Ky, plan.Kx, tile);
    maps.middleCols(static_cast<Eigen::Index>(begin), static_cast<Eigen::Index>(column.size())) = tile;
    prev_x = x0;
    begin = end;
  }
}

Eigen::MatrixXf projectMaps(const FactorPlan& plan, const Eigen::MatrixXf& maps) {
  if (plan.dense_product) return plan.coefficients * maps;
  const Eigen::Index np = maps.cols();
  Eigen::MatrixXf out(plan.dim, np);
  Eigen::MatrixXf sel(static_cast<Eigen::Index>(plan.mixed_src.size()), np), mixed;
  for (Eigen::Index p = 0; p < np; ++p) {
    const float* m = maps.data() + p * maps.rows();
    float* o = out.data() + p * plan.dim;
    for (std::size_t k = 0; k < plan.single_row.size(); ++k) o[plan.single_row[k]] = plan.single_coef[k] * m[plan.single_src[k]];
    float* s = sel.data() + p * sel.rows();
    for (std::size_t k = 0; k < plan.mixed_src.size(); ++k) s[k] = m[plan.mixed_src[k]];
  }
  if (!plan.mixed_row.empty()) {
    mixed.noalias() = plan.mixed_coef * sel;
    for (std::size_t i = 0; i < plan.mixed_row.size(); ++i) out.row(plan.mixed_row[i]) = mixed.row(static_cast<Eigen::Index>(i));
  }
  return out;
}

double tiledMapMadds(const FactorPlan& plan, const std::vector<core::GridPatch>& patches, int height, int patch_size,
                     int step) {
  const double nx = patches.empty() ? 0 : static_cast<double>(patches.back().x - patches.front().x) / step + 1;
  const double ps = patch_size;
  const double columns = nx * plan.attributeRows() * height * ps * plan.Kx.cols();
  return columns + static_cast<double>(patches.size()) *
                       (plan.Kx.cols() * plan.attributeRows() * ps * plan.Ky.cols() + plan.projectionMadds());
}

PatternPlan makePatternPlan(const core::KernelPCAProjection& P, const std::vector<Eigen::MatrixXd>& attr_grams,
                            const Eigen::MatrixXd& Ky, const Eigen::MatrixXd& Kx) {
  std::vector<int> sizes;
  Eigen::Index np = 1;
  for (const auto& G : attr_grams) sizes.push_back(static_cast<int>(G.rows())), np *= G.rows();
  const Eigen::Index na = Ky.cols(), nb = Kx.cols();
  checkSize(P, np * na * nb);
  PatternPlan plan;
  plan.dim = P.dim();
  plan.n_patterns = static_cast<int>(np);
  std::vector<Eigen::Index> support;
  Eigen::MatrixXd coeff;
  std::vector<Eigen::MatrixXd> M;  // tab(t, p) = prod_d M_d(t_d, p_d)
  Eigen::MatrixXd Ky_t = Ky, Kx_t = Kx;
  const std::size_t m = attr_grams.size();
  if (matchesKronecker(P, sizes, na, nb)) {
    const auto& ks = *P.kronecker;
    plan.structured = true;
    support = ks.support;
    coeff = ks.coefficients;
    for (std::size_t d = 0; d < m; ++d) M.push_back(ks.factor_eigenvectors[d].transpose() * attr_grams[d]);
    Ky_t = Ky * ks.factor_eigenvectors[m];
    Kx_t = Kx * ks.factor_eigenvectors[m + 1];
  } else {
    support.resize(static_cast<std::size_t>(np * na * nb));
    for (std::size_t s = 0; s < support.size(); ++s) support[s] = static_cast<Eigen::Index>(s);
    coeff = P.E;
    M = attr_grams;
  }
  const Compact c = compactSupport(support, np, na);
  plan.Ky = columns(Ky_t, c.as);
  plan.Kx = columns(Kx_t, c.bs);
  // Group support elements by spatial pair.
  std::map<std::pair<Eigen::Index, Eigen::Index>, std::vector<std::size_t>> by_pair;
  for (std::size_t k = 0; k < support.size(); ++k) {
    const Split x = split(support[k], np, na);
    const auto ia = std::lower_bound(c.as.begin(), c.as.end(), x.a) - c.as.begin();
    const auto ib = std::lower_bound(c.bs.begin(), c.bs.end(), x.b) - c.bs.begin();
    by_pair[{ia, ib}].push_back(k);
  }
  plan.Q.resize(plan.dim, np * static_cast<Eigen::Index>(by_pair.size()));
  Eigen::Index j = 0;
  for (const auto& [pair, members] : by_pair) {
    plan.pair_a.push_back(static_cast<int>(pair.first));
    plan.pair_b.push_back(static_cast<int>(pair.second));
    const Eigen::Index nm = static_cast<Eigen::Index>(members.size());
    Eigen::MatrixXd Cj(plan.dim, nm), Tj(nm, np);
    for (Eigen::Index k = 0; k < nm; ++k) {
      const Eigen::Index s = support[members[static_cast<std::size_t>(k)]];
      Cj.col(k) = coeff.col(static_cast<Eigen::Index>(members[static_cast<std::size_t>(k)]));
      const std::vector<int> td = digits(split(s, np, na).t, sizes);
      for (Eigen::Index p = 0; p < np; ++p) {
        double v = 1.0;
        Eigen::Index rest = p;
        for (std::size_t d = 0; d < m; ++d) {
          v *= M[d](td[d], rest % sizes[d]);
          rest /= sizes[d];
        }
        Tj(k, p) = v;
      }
    }
    plan.Q.middleCols(j * np, np) = (Cj * Tj).cast<float>();
    ++j;
  }
  return plan;
}

}  // namespace kdes::image::detail
