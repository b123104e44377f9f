#pragma once
// Saving and loading the pooling layer's learned objects in a ModelArchive group.
//
// EMK (one group per descriptor type, e.g. "pooling/depth_gradient"):
//   <group>/type    string  "emk"
//   <group>/params  json    {"gamma", "ridge", "pyramid_levels", "strongest_per_word"}
//   <group>/words   f32     d x K (one word per column)
//   <group>/G       f32     K x K, upper triangular, G^T G = inv(K_B)
// PCA:
//   <group>/type "pca", <group>/params {"num_components", "whiten"},
//   <group>/mean f32 D x 1, <group>/components f32 D x k, <group>/explained_variance f64 k x 1
// Loading checks the type, the shapes, and (when given) that the stored configuration
// equals the expected one; problems are io::ModelFileError naming the file and entry.
#include <string>

#include "kdes/io/model_archive.h"
#include "kdes/pooling/emk.h"
#include "kdes/pooling/pca.h"

namespace kdes::pooling {

/// \brief Writes a fitted EMK's parameters, codebook and G into `group` (layout above).
/// \throws std::logic_error when `emk` is not fitted; std::invalid_argument when the entry
///         names are invalid or clash with existing groups (io::ModelArchive).
void saveEMK(io::ModelArchive& archive, const std::string& group, const EMK& emk);
/// \brief Reads the EMK saved in `group`.
/// \throws io::ModelFileError naming the file and the entry when an entry is missing, of
///         the wrong type or shape, or the parameters are invalid or do not fit the model.
EMK loadEMK(const io::ModelArchive& archive, const std::string& group);
/// \brief As loadEMK, and fails (io::ModelFileError, both parameter sets quoted) unless the
/// stored parameters equal `expected` exactly.
EMK loadEMK(const io::ModelArchive& archive, const std::string& group, const EMKParams& expected);

/// \brief Writes a fitted PCA into `group` (layout above). \throws as saveEMK.
void savePCA(io::ModelArchive& archive, const std::string& group, const PCA& pca);
/// \brief Reads the PCA saved in `group`. \throws as loadEMK.
PCA loadPCA(const io::ModelArchive& archive, const std::string& group);

/// \brief EMKParams as the JSON object stored in `<group>/params` and in configurations.
nlohmann::json toJson(const EMKParams& p);
/// \brief The inverse of toJson(EMKParams): every key required, no others.
/// \throws std::invalid_argument naming a missing, extra or mistyped key.
EMKParams emkParamsFromJson(const nlohmann::json& j);

}  // namespace kdes::pooling
