#pragma once
// Helpers for the readers of a model file's typed groups ("<group>/type" names what the
// group holds: "emk", "pca", "linear_svm", ...; see docs/model_file.md). Shared by the
// pooling and learning layers' serialization so their errors read the same way.
#include <string>

#include "kdes/io/model_archive.h"

namespace kdes::io {

/// Throws ModelFileError(BadContent) naming the file unless `<group>/type` is `type`
/// (ModelFileError(MissingEntry) when the group has no type entry).
void expectGroupType(const ModelArchive& a, const std::string& group, const std::string& type);

/// Throws ModelFileError(BadContent): "<file>: group '<group>': <what>".
[[noreturn]] void badGroup(const ModelArchive& a, const std::string& group, const std::string& what);

}  // namespace kdes::io
