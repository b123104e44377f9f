#pragma once
// Writing a whole file so that readers see either the old or the new content, never a
// half-written one: the bytes go to a temporary file in the same folder, which is
// flushed, fsync'ed and renamed over the target.
#include <cstddef>
#include <string>
#include <utility>
#include <vector>

namespace kdes::io {

/// Throws std::runtime_error naming `path` when the file cannot be created, written
/// completely (e.g. the disk is full) or renamed into place; the temporary is removed.
/// The message is "<path>: <what failed>: <strerror>" (e.g. "File too large", "No space
/// left on device").
void writeFileAtomically(const std::string& path, const std::string& bytes);
/// The same for `size` bytes at `data` (no copy of a large buffer).
void writeFileAtomically(const std::string& path, const char* data, std::size_t size);
/// The same for the concatenation of `pieces` (pointer, size), written in order.
void writeFileAtomically(const std::string& path, const std::vector<std::pair<const char*, std::size_t>>& pieces);

/// The mkstemp template of `path`'s temporary: "<folder>/.<name>.tmp.XXXXXX". Every atomic
/// writer of kdes (this one, io::ModelArchiveWriter) names its temporary so, which is how
/// a killed writer's leftovers are recognised.
std::string temporaryTemplate(const std::string& path);
/// fsync of the folder that holds `path`, so a rename into it is durable (best effort: an
/// error is ignored, the rename is atomic already).
void syncParentFolder(const std::string& path);

}  // namespace kdes::io
