#pragma once
// Per-descriptor EMK kernel widths of the reference package (kdes_2.0 demo_rgbd): the
// word kernel k(x, b) = exp(-gamma ||x - b||^2) uses a gamma matched to the scale of each
// descriptor. The pipeline looks them up by descriptor name.
#include <stdexcept>
#include <string>

namespace kdes::pooling {

/// \name Package EMK gammas (kdes_2.0, demo_rgbd settings)
/// \{
inline constexpr double kEmkGammaGradient = 0.001;  ///< depth and RGB gradient KDES
inline constexpr double kEmkGammaDepthLBP = 0.1;    ///< depth LBP KDES
inline constexpr double kEmkGammaSpin = 0.1;        ///< normal / spin KDES
inline constexpr double kEmkGammaSize = 1.0;        ///< size KDES
inline constexpr double kEmkGammaRgbLBP = 0.01;     ///< RGB LBP KDES
inline constexpr double kEmkGammaColor = 0.01;      ///< colour KDES
/// \}

/// \name Package defaults of codebook learning and pooling
/// \{
inline constexpr int kEmkNumWords = 1000;               ///< words per descriptor type
inline constexpr int kEmkSamplesPerFrame = 10;          ///< descriptors sampled per training frame
inline constexpr int kEmkKMeansIterations = 50;         ///< Lloyd iterations
inline constexpr double kEmkRidge = 1e-6;               ///< K_B + 1e-6 I before inversion
inline constexpr double kPowerTransformExponent = 0.3;  ///< sign(x) |x|^0.3 before the SVM
/// \}

/// \brief The package gamma for a descriptor name.
/// \param descriptor  "depth_gradient", "rgb_gradient", "gradient", "depth_lbp", "rgb_lbp",
///                    "spin", "normal", "size", "color" or "colour".
/// \throws std::invalid_argument naming the unknown name and the known ones.
inline double packageEmkGamma(const std::string& descriptor) {
  if (descriptor == "depth_gradient" || descriptor == "rgb_gradient" || descriptor == "gradient")
    return kEmkGammaGradient;
  if (descriptor == "depth_lbp") return kEmkGammaDepthLBP;
  if (descriptor == "spin" || descriptor == "normal") return kEmkGammaSpin;
  if (descriptor == "size") return kEmkGammaSize;
  if (descriptor == "rgb_lbp") return kEmkGammaRgbLBP;
  if (descriptor == "color" || descriptor == "colour") return kEmkGammaColor;
  throw std::invalid_argument("packageEmkGamma: unknown descriptor '" + descriptor +
                              "' (known: depth_gradient, rgb_gradient, depth_lbp, rgb_lbp, spin, "
                              "normal, size, color)");
}

}  // namespace kdes::pooling
