#pragma once
// Helpers for the readers of a model file's typed groups ("<group>/type" names what the
// group holds: "emk", "pca", "linear_svm", ...; see docs/model_file.md). Shared by the
// pooling and learning layers' serialization so their errors read the same way.
#include <string>

#include "kdes/io/model_archive.h"

namespace kdes::io {

/// \brief Checks that the string entry `<group>/type` is `type`.
/// \param a the archive (its source() names the file in errors).
/// \param group the group's name, without a trailing '/'.
/// \param type the expected type ("emk", "pca", "linear_svm", ...).
/// \throws ModelFileError(BadContent) naming the file unless `<group>/type` is `type`
/// (ModelFileError(MissingEntry) when the group has no type entry, WrongType when it is
/// not a string entry).
void expectGroupType(const ModelArchive& a, const std::string& group, const std::string& type);

/// \brief Reports an inconsistent group; never returns.
/// \param a the archive (its source() names the file).
/// \param group the group's name.
/// \param what the problem.
/// \throws ModelFileError(BadContent): "<file>: group '<group>': <what>".
[[noreturn]] void badGroup(const ModelArchive& a, const std::string& group, const std::string& what);

}  // namespace kdes::io
