// Model-file groups of the learning layer (see serialization.h).
#include "kdes/learning/serialization.h"

#include <cstdio>
#include <stdexcept>

#include "kdes/io/archive_group.h"
#include "kdes/io/json_fields.h"

namespace kdes::learning {
namespace {

Eigen::MatrixXd asColumn(const std::vector<double>& v) {
  return Eigen::Map<const Eigen::VectorXd>(v.data(), static_cast<Eigen::Index>(v.size()));
}
std::vector<double> asVector(const Eigen::MatrixXd& m) {
  return std::vector<double>(m.data(), m.data() + m.size());
}

// Reads <group>/params through read(fields) (every key must be read); a missing, extra
// or mistyped key is a ModelFileError naming the file and the group.
template <typename Read>
void readParams(const io::ModelArchive& a, const std::string& g, Read&& read) {
  try {
    io::JsonFields f(a.getJson(g + "/params"), "params");
    read(f);
    f.finish();
  } catch (const std::invalid_argument& e) {
    io::badGroup(a, g, e.what());
  }
}

// The estimator configured by `params` with the learned `model` installed; a model that
// does not fit the configuration is a ModelFileError naming the file and the group.
template <typename Estimator, typename Params, typename Model>
Estimator withModel(const io::ModelArchive& a, const std::string& g, const Params& params,
                    Model model) {
  try {
    Estimator e(params);
    e.setModel(std::move(model));
    return e;
  } catch (const std::invalid_argument& e) {
    io::badGroup(a, g, e.what());
  }
}

}  // namespace

void saveLinearSVM(io::ModelArchive& a, const std::string& g, const LinearSVM& svm) {
  const LinearSVMModel& m = svm.model();
  const LinearSVMParams& p = svm.params();
  a.putString(g + "/type", "linear_svm");
  a.putJson(g + "/params", {{"solver", static_cast<int>(p.solver)},
                            {"C", p.C},
                            {"bias", p.bias},
                            {"eps", p.eps},
                            {"rand_seed", p.rand_seed},
                            {"implementation", linearImplementationName(p.implementation)}});
  a.putMatrix(g + "/weights", m.W);
  a.putInts(g + "/labels", m.labels);
  a.putInts(g + "/dim", {m.dim});
}

LinearSVM loadLinearSVM(const io::ModelArchive& a, const std::string& g) {
  io::expectGroupType(a, g, "linear_svm");
  LinearSVMParams p;
  readParams(a, g, [&](io::JsonFields& f) {
    p.solver = static_cast<LinearSolver>(f.get<int>("solver"));
    p.C = f.get<double>("C");
    p.bias = f.get<double>("bias");
    p.eps = f.get<double>("eps");
    p.rand_seed = f.get<unsigned>("rand_seed");
    // Files written before the in-place solver have no key: liblinear trained them. A
    // name this build does not know (a newer kdes's solver) is an error, not a guess.
    p.implementation = f.has("implementation") ? parseLinearImplementation(f.get<std::string>("implementation"))
                                               : LinearImplementation::Liblinear;
  });
  LinearSVMModel m;
  m.dim = a.getInts(g + "/dim", 1)[0];
  m.labels = a.getInts(g + "/labels");
  m.bias = p.bias;
  m.W = a.getMatrix<Eigen::MatrixXd>(g + "/weights", m.dim + (p.bias >= 0 ? 1 : 0));
  return withModel<LinearSVM>(a, g, p, std::move(m));
}

void saveKernelSVM(io::ModelArchive& a, const std::string& g, const KernelSVM& svm) {
  const KernelSVMModel& m = svm.model();
  const KernelSVMParams& p = svm.params();
  a.putString(g + "/type", "kernel_svm");
  a.putJson(g + "/params", {{"kernel", static_cast<int>(m.kernel)},
                            {"C", p.C},
                            {"gamma", m.gamma},
                            {"degree", m.degree},
                            {"coef0", m.coef0},
                            {"probability", !m.probA.empty()},
                            {"dim", m.dim}});
  a.putMatrix(g + "/support_vectors", m.support_vectors);
  a.putMatrix(g + "/sv_coef", m.sv_coef);
  a.putMatrix(g + "/rho", asColumn(m.rho));
  if (!m.probA.empty()) {
    a.putMatrix(g + "/probA", asColumn(m.probA));
    a.putMatrix(g + "/probB", asColumn(m.probB));
  }
  a.putInts(g + "/labels", m.labels);
  a.putInts(g + "/nSV", m.nSV);
}

KernelSVM loadKernelSVM(const io::ModelArchive& a, const std::string& g) {
  io::expectGroupType(a, g, "kernel_svm");
  KernelSVMParams p;
  KernelSVMModel m;
  readParams(a, g, [&](io::JsonFields& f) {
    m.kernel = static_cast<KernelType>(f.get<int>("kernel"));
    p.kernel = m.kernel;
    p.C = f.get<double>("C");
    m.gamma = p.gamma = f.get<double>("gamma");
    m.degree = p.degree = f.get<int>("degree");
    m.coef0 = p.coef0 = f.get<double>("coef0");
    p.probability = f.get<bool>("probability");
    m.dim = f.get<int>("dim");
  });
  m.labels = a.getInts(g + "/labels");
  const long k = static_cast<long>(m.labels.size());
  m.nSV = a.getInts(g + "/nSV", k);
  m.support_vectors = a.getMatrix<Eigen::MatrixXd>(g + "/support_vectors", m.dim);
  const long l = static_cast<long>(m.support_vectors.cols());
  m.sv_coef = a.getMatrix<Eigen::MatrixXd>(g + "/sv_coef", k - 1, l);
  m.rho = asVector(a.getMatrix<Eigen::MatrixXd>(g + "/rho", k * (k - 1) / 2, 1));
  if (p.probability) {
    m.probA = asVector(a.getMatrix<Eigen::MatrixXd>(g + "/probA", k * (k - 1) / 2, 1));
    m.probB = asVector(a.getMatrix<Eigen::MatrixXd>(g + "/probB", k * (k - 1) / 2, 1));
  }
  return withModel<KernelSVM>(a, g, p, std::move(m));
}

void saveFeatureScaler(io::ModelArchive& a, const std::string& g, const FeatureScaler& s) {
  const FeatureScalerModel& m = s.model();
  a.putString(g + "/type", "feature_scaler");
  a.putJson(g + "/params",
            {{"mode", s.params().mode == ScalingMode::MinMax ? "minmax" : "standardize"},
             {"lower", s.params().lower},
             {"upper", s.params().upper}});
  a.putMatrix(g + "/scale", Eigen::MatrixXd(m.scale));
  a.putMatrix(g + "/shift", Eigen::MatrixXd(m.shift));
}

FeatureScaler loadFeatureScaler(const io::ModelArchive& a, const std::string& g) {
  io::expectGroupType(a, g, "feature_scaler");
  FeatureScalerParams p;
  std::string mode;
  readParams(a, g, [&](io::JsonFields& f) {
    mode = f.get<std::string>("mode");
    p.lower = f.get<double>("lower");
    p.upper = f.get<double>("upper");
  });
  if (mode != "minmax" && mode != "standardize") io::badGroup(a, g, "unknown scaling mode '" + mode + "'");
  p.mode = mode == "minmax" ? ScalingMode::MinMax : ScalingMode::Standardize;
  FeatureScalerModel m;
  m.scale = a.getMatrix<Eigen::MatrixXd>(g + "/scale", -1, 1).col(0);
  m.shift = a.getMatrix<Eigen::MatrixXd>(g + "/shift", m.scale.size(), 1).col(0);
  return withModel<FeatureScaler>(a, g, p, std::move(m));
}

void writeLibsvmFormat(const std::string& path, const Eigen::MatrixXf& X,
                       const std::vector<int>& labels) {
  if (static_cast<std::size_t>(X.cols()) != labels.size())
    throw std::invalid_argument("writeLibsvmFormat: " + std::to_string(X.cols()) + " samples but " +
                                std::to_string(labels.size()) + " labels");
  std::FILE* f = std::fopen(path.c_str(), "w");
  if (!f) throw std::runtime_error(path + ": cannot open for writing");
  for (Eigen::Index j = 0; j < X.cols(); ++j) {
    std::fprintf(f, "%d", labels[static_cast<std::size_t>(j)]);
    for (Eigen::Index i = 0; i < X.rows(); ++i)
      if (X(i, j) != 0.f)
        std::fprintf(f, " %ld:%.17g", static_cast<long>(i + 1), static_cast<double>(X(i, j)));
    std::fputc('\n', f);
  }
  if (std::fclose(f) != 0) throw std::runtime_error(path + ": write failed");
}

}  // namespace kdes::learning
