#pragma once
#include <stdexcept>
#include <string>

namespace kdes::frames {

/// \brief An input file that cannot be used. what() names the file and the problem
/// ("<path>: <problem>").
class FrameError : public std::runtime_error {
 public:
  /// \brief What is wrong with the file.
  enum class Kind {
    MissingFile,   ///< a required file does not exist, or a file is a dangling link
    Unreadable,    ///< the file exists but cannot be read
    CorruptImage,  ///< not a decodable image (corrupt, truncated, not a PNG)
    WrongType,     ///< decodes, but the pixel type is wrong (8-bit depth, colour depth, ...)
    SizeMismatch,  ///< colour, depth and mask differ in size
    EmptyImage,    ///< zero width or height
    BadLocation,   ///< _loc.txt does not hold "x,y" with 1-based integers
    BadName,       ///< file name does not parse as <category>_<instance>_<video>_<frame>
    NoDepth,       ///< no valid (non-zero) depth pixel, or none inside the mask
  };

  /// \brief Creates the error; what() becomes "<path>: <problem>".
  /// \param kind what is wrong.
  /// \param path the offending file.
  /// \param problem human-readable description.
  FrameError(Kind kind, std::string path, const std::string& problem)
      : std::runtime_error(path + ": " + problem), kind_(kind), path_(std::move(path)) {}

  /// \brief What is wrong with the file.
  Kind kind() const { return kind_; }
  /// \brief The offending file's path.
  const std::string& path() const { return path_; }

 private:
  Kind kind_;
  std::string path_;
};

}  // namespace kdes::frames
