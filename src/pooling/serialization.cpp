// Model-file groups of the pooling layer (see serialization.h).
#include "kdes/pooling/serialization.h"

#include <stdexcept>

#include "kdes/io/archive_group.h"
#include "kdes/io/json_fields.h"

namespace kdes::pooling {
nlohmann::json toJson(const EMKParams& p) {
  return {{"gamma", p.gamma},
          {"ridge", p.ridge},
          {"pyramid_levels", p.pyramid_levels},
          {"strongest_per_word", p.strongest_per_word}};
}

EMKParams emkParamsFromJson(const nlohmann::json& j) {
  io::JsonFields f(j, "EMK parameters");
  EMKParams p;
  p.gamma = f.get<double>("gamma");
  p.ridge = f.get<double>("ridge");
  p.pyramid_levels = f.get<std::vector<int>>("pyramid_levels");
  p.strongest_per_word = f.get<bool>("strongest_per_word");
  f.finish();
  return p;
}

void saveEMK(io::ModelArchive& a, const std::string& group, const EMK& emk) {
  const EMKModel& m = emk.model();
  a.putString(group + "/type", "emk");
  a.putJson(group + "/params", toJson(emk.params()));
  a.putMatrix(group + "/words", m.words);
  a.putMatrix(group + "/G", m.G);
}

EMK loadEMK(const io::ModelArchive& a, const std::string& group) {
  io::expectGroupType(a, group, "emk");
  EMKParams p;
  try {
    p = emkParamsFromJson(a.getJson(group + "/params"));
  } catch (const std::invalid_argument& e) {
    io::badGroup(a, group, e.what());
  }
  EMKModel m;
  m.words = a.getMatrix<Eigen::MatrixXf>(group + "/words");
  const long K = static_cast<long>(m.words.cols());
  m.G = a.getMatrix<Eigen::MatrixXf>(group + "/G", K, K);
  m.gamma = p.gamma;
  m.ridge = p.ridge;
  try {
    EMK emk(p);
    emk.setModel(std::move(m));
    return emk;
  } catch (const std::invalid_argument& e) {
    io::badGroup(a, group, e.what());
  }
}

EMK loadEMK(const io::ModelArchive& a, const std::string& group, const EMKParams& expected) {
  EMK emk = loadEMK(a, group);
  const EMKParams& p = emk.params();
  if (p.gamma != expected.gamma || p.ridge != expected.ridge ||
      p.pyramid_levels != expected.pyramid_levels ||
      p.strongest_per_word != expected.strongest_per_word)
    io::badGroup(a, group,
        "stored EMK parameters " + toJson(p).dump() + " differ from the configuration " +
            toJson(expected).dump());
  return emk;
}

void savePCA(io::ModelArchive& a, const std::string& group, const PCA& pca) {
  const PCAModel& m = pca.model();
  a.putString(group + "/type", "pca");
  a.putJson(group + "/params",
            {{"num_components", pca.params().num_components}, {"whiten", pca.params().whiten}});
  a.putMatrix(group + "/mean", Eigen::MatrixXf(m.mean));
  a.putMatrix(group + "/components", m.components);
  a.putMatrix(group + "/explained_variance", Eigen::MatrixXd(m.explained_variance));
}

PCA loadPCA(const io::ModelArchive& a, const std::string& group) {
  io::expectGroupType(a, group, "pca");
  PCAParams p;
  try {
    io::JsonFields f(a.getJson(group + "/params"), "params");
    p.num_components = f.get<int>("num_components");
    p.whiten = f.get<bool>("whiten");
    f.finish();
  } catch (const std::invalid_argument& e) {
    io::badGroup(a, group, e.what());
  }
  PCAModel m;
  const Eigen::MatrixXf mean = a.getMatrix<Eigen::MatrixXf>(group + "/mean", -1, 1);
  m.mean = mean.col(0);
  m.components = a.getMatrix<Eigen::MatrixXf>(group + "/components", mean.rows(), p.num_components);
  m.explained_variance =
      a.getMatrix<Eigen::MatrixXd>(group + "/explained_variance", p.num_components, 1).col(0);
  PCA pca(p);
  try {
    pca.setModel(std::move(m));
  } catch (const std::invalid_argument& e) {
    io::badGroup(a, group, e.what());
  }
  return pca;
}

}  // namespace kdes::pooling
