#pragma once
// Readers for the reference package's golden outputs (../shared/reference/golden).
#include <Eigen/Core>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>

#include "kdes/frames/rgbd_frame.h"
#include "test_utils.h"

namespace kdes::test {

inline std::filesystem::path goldenDir() { return sharedReference() / "golden"; }

template <typename T>
Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic> readColumnMajor(const std::filesystem::path& p, Eigen::Index rows,
                                                                      Eigen::Index cols) {
  std::ifstream f(p, std::ios::binary);
  if (!f) throw std::runtime_error("cannot open " + p.string());
  std::vector<T> buf(static_cast<std::size_t>(rows * cols));
  f.read(reinterpret_cast<char*>(buf.data()), static_cast<std::streamsize>(buf.size() * sizeof(T)));
  if (!f) throw std::runtime_error("short read " + p.string());
  Eigen::MatrixXd M(rows, cols);
  for (Eigen::Index i = 0; i < rows * cols; ++i) M.data()[i] = static_cast<double>(buf[static_cast<std::size_t>(i)]);
  return M;
}

inline nlohmann::json readJson(const std::filesystem::path& p) {
  std::ifstream f(p);
  if (!f) throw std::runtime_error("cannot open " + p.string());
  return nlohmann::json::parse(f);
}

struct GoldenDescriptor {
  Eigen::MatrixXd F;          // dim x N
  Eigen::VectorXd x, y;       // 1-based reference positions
  int width = 0, height = 0;
};

inline GoldenDescriptor readGolden(const std::string& frame, const std::string& name) {
  const auto dir = goldenDir() / frame;
  const nlohmann::json j = readJson(dir / (name + ".json"));
  GoldenDescriptor g;
  const Eigen::Index dim = j["shape"][0], n = j["shape"][1];
  g.F = readColumnMajor<float>(dir / (name + ".bin"), dim, n);
  g.x.resize(n), g.y.resize(n);
  for (Eigen::Index i = 0; i < n; ++i) g.x[i] = j["x"][static_cast<std::size_t>(i)], g.y[i] = j["y"][static_cast<std::size_t>(i)];
  g.width = j["width"], g.height = j["height"];
  return g;
}

inline kdes::frames::RGBDFrame loadGoldenFrame(const nlohmann::json& entry) {
  const std::string input_dir = entry["input_dir"];  // "shared/data/..."
  const auto dir = sharedDir() / std::filesystem::path(input_dir).lexically_relative("shared");
  return kdes::frames::loadFrame(kdes::frames::FramePaths::forCrop(dir.string(), entry["frame"]));
}

}  // namespace kdes::test
