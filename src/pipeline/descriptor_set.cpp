#include "kdes/pipeline/descriptor_set.h"

#include <algorithm>
#include <sstream>
#include <stdexcept>

namespace kdes::pipeline {

const std::vector<DescriptorType>& allDescriptorTypes() {
  static const std::vector<DescriptorType> all{
      DescriptorType::DepthGradient, DescriptorType::DepthLBP, DescriptorType::Size,
      DescriptorType::KPCA,          DescriptorType::Spin,     DescriptorType::RGBGradient,
      DescriptorType::RGBLBP,        DescriptorType::Color,    DescriptorType::Covariance};
  return all;
}

std::string descriptorName(DescriptorType t) {
  switch (t) {
    case DescriptorType::DepthGradient: return "depth-gradient";
    case DescriptorType::DepthLBP: return "depth-lbp";
    case DescriptorType::Size: return "size";
    case DescriptorType::KPCA: return "kpca";
    case DescriptorType::Spin: return "spin";
    case DescriptorType::RGBGradient: return "rgb-gradient";
    case DescriptorType::RGBLBP: return "rgb-lbp";
    case DescriptorType::Color: return "color";
    case DescriptorType::Covariance: return "covariance";
  }
  return "?";
}

DescriptorType parseDescriptorName(const std::string& name) {
  for (DescriptorType t : allDescriptorTypes())
    if (descriptorName(t) == name) return t;
  throw std::invalid_argument("unknown descriptor \"" + name +
                              "\" (expected one of depth-gradient, depth-lbp, size, kpca, spin, rgb-gradient, "
                              "rgb-lbp, color, covariance, or a group: depth, rgb, all)");
}

std::vector<DescriptorType> parseDescriptorList(const std::string& list) {
  std::vector<DescriptorType> chosen;
  std::stringstream ss(list);
  std::string item;
  while (std::getline(ss, item, ',')) {
    item.erase(0, item.find_first_not_of(" \t"));
    item.erase(item.find_last_not_of(" \t") + 1);
    if (item.empty()) continue;
    if (item == "all") {
      chosen = allDescriptorTypes();
    } else if (item == "depth") {
      for (auto t : {DescriptorType::DepthGradient, DescriptorType::DepthLBP, DescriptorType::Size,
                     DescriptorType::KPCA, DescriptorType::Spin})
        chosen.push_back(t);
    } else if (item == "rgb") {
      for (auto t : {DescriptorType::RGBGradient, DescriptorType::RGBLBP, DescriptorType::Color}) chosen.push_back(t);
    } else {
      chosen.push_back(parseDescriptorName(item));
    }
  }
  if (chosen.empty()) throw std::invalid_argument("empty descriptor list \"" + list + "\"");
  std::vector<DescriptorType> out;
  for (DescriptorType t : allDescriptorTypes())
    if (std::find(chosen.begin(), chosen.end(), t) != chosen.end()) out.push_back(t);
  return out;
}

std::string joinDescriptorNames(const std::vector<DescriptorType>& types) {
  std::string s;
  for (DescriptorType t : types) s += (s.empty() ? "" : ",") + descriptorName(t);
  return s;
}

std::vector<std::string> canonicalDescriptorNames(const std::vector<std::string>& names) {
  if (names.empty()) throw std::invalid_argument("empty descriptor list");
  std::vector<DescriptorType> chosen;
  for (const auto& n : names) chosen.push_back(parseDescriptorName(n));
  std::vector<std::string> out;
  for (DescriptorType t : allDescriptorTypes())
    if (std::find(chosen.begin(), chosen.end(), t) != chosen.end()) out.push_back(descriptorName(t));
  return out;
}

bool isPooled(DescriptorType t) { return t != DescriptorType::Covariance; }

bool needsColor(DescriptorType t) {
  return t == DescriptorType::RGBGradient || t == DescriptorType::RGBLBP || t == DescriptorType::Color;
}

bool needsCloud(DescriptorType t) {
  return t == DescriptorType::Size || t == DescriptorType::KPCA || t == DescriptorType::Spin;
}

}  // namespace kdes::pipeline
