#pragma once
// Saving and loading the learning layer's fitted objects in a ModelArchive group.
//
// LinearSVM:   <group>/type "linear_svm", <group>/params json {solver, C, bias, eps},
//              <group>/weights f64 (dim [+1]) x nr_w, <group>/labels i32, <group>/dim i32 [1]
// KernelSVM:   <group>/type "kernel_svm", <group>/params json {kernel, C, gamma, degree,
//              coef0, probability}, <group>/support_vectors f64 dim x l,
//              <group>/sv_coef f64 (k-1) x l, <group>/rho f64 (k(k-1)/2) x 1,
//              [<group>/probA, <group>/probB f64 (k(k-1)/2) x 1], <group>/labels i32,
//              <group>/nSV i32. Stored by fields (not libsvm's text format, which prints
//              support vectors with 8 significant digits): loads are bit-exact.
// FeatureScaler: <group>/type "feature_scaler", <group>/params json {mode, lower, upper},
//              <group>/scale, <group>/shift f64 dim x 1.
// Problems are io::ModelFileError naming the file and the group.
#include <string>

#include "kdes/io/model_archive.h"
#include "kdes/learning/feature_scaler.h"
#include "kdes/learning/kernel_svm.h"
#include "kdes/learning/linear_svm.h"

namespace kdes::learning {

/// \brief Writes a fitted LinearSVM's parameters and model into `group` (layout above).
/// \throws std::logic_error when `svm` is not fitted; std::invalid_argument when the
///         entry names are taken or invalid (io::ModelArchive).
void saveLinearSVM(io::ModelArchive& archive, const std::string& group, const LinearSVM& svm);
/// \brief Reads the LinearSVM saved in `group`; its decisions are bit-identical to the saved one's.
/// \throws io::ModelFileError naming the file and the group when an entry is missing, of
///         the wrong type or shape, or the parameters and model do not fit together (files
///         written before the "implementation" key load as liblinear-trained).
LinearSVM loadLinearSVM(const io::ModelArchive& archive, const std::string& group);

/// \brief Writes a fitted KernelSVM into `group` (layout above). \throws as saveLinearSVM.
void saveKernelSVM(io::ModelArchive& archive, const std::string& group, const KernelSVM& svm);
/// \brief Reads the KernelSVM saved in `group`, bit-exact. \throws as loadLinearSVM.
KernelSVM loadKernelSVM(const io::ModelArchive& archive, const std::string& group);

/// \brief Writes a fitted FeatureScaler into `group` (layout above). \throws as saveLinearSVM.
void saveFeatureScaler(io::ModelArchive& archive, const std::string& group,
                       const FeatureScaler& scaler);
/// \brief Reads the FeatureScaler saved in `group`. \throws as loadLinearSVM.
FeatureScaler loadFeatureScaler(const io::ModelArchive& archive, const std::string& group);

/// \brief Writes X (dim x N, samples as columns) and labels in libsvm's text format
/// ("label index:value ...", 1-based indices, zeros omitted, values with 17 significant
/// digits so the tools parse exactly the doubles the in-memory path trains on: 9 digits
/// would round-trip the float, but not its double value), for liblinear-train /
/// svm-train. Throws
/// std::runtime_error naming the file when it cannot be written.
void writeLibsvmFormat(const std::string& path, const Eigen::MatrixXf& X,
                       const std::vector<int>& labels);

}  // namespace kdes::learning
