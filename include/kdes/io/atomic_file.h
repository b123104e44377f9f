#pragma once
// Writing a whole file so that readers see either the old or the new content, never a
// half-written one: the bytes go to a temporary file in the same folder, which is
// flushed, fsync'ed and renamed over the target.
#include <cstddef>
#include <string>
#include <utility>
#include <vector>

namespace kdes::io {

/// \brief Writes `bytes` to `path` atomically (temporary in the same folder, fsync, rename,
/// fsync of the folder); the file gets mode 0644.
/// \param path the target file.
/// \param bytes the whole new content.
/// \throws std::runtime_error naming `path` when the file cannot be created, written
/// completely (e.g. the disk is full), flushed to disk or renamed into place; the
/// temporary is removed.
/// The message is "<path>: <what failed>: <strerror>" (e.g. "File too large", "No space
/// left on device").
void writeFileAtomically(const std::string& path, const std::string& bytes);
/// \brief The same for `size` bytes at `data` (no copy of a large buffer).
/// \throws std::runtime_error as above.
void writeFileAtomically(const std::string& path, const char* data, std::size_t size);
/// \brief The same for the concatenation of `pieces` (pointer, size), written in order.
/// \throws std::runtime_error as above.
void writeFileAtomically(const std::string& path, const std::vector<std::pair<const char*, std::size_t>>& pieces);

/// \brief The mkstemp template of `path`'s temporary: "<folder>/.<name>.tmp.XXXXXX".
///
/// Every atomic
/// writer of kdes (this one, io::ModelArchiveWriter) names its temporary so, which is how
/// a killed writer's leftovers are recognised.
/// \param path the target file (folder "." when it has none).
/// \return the template, to be passed to mkstemp.
std::string temporaryTemplate(const std::string& path);
/// \brief fsync of the folder that holds `path`, so a rename into it is durable (best effort: an
/// error is ignored, the rename is atomic already). Never throws.
void syncParentFolder(const std::string& path);

}  // namespace kdes::io
