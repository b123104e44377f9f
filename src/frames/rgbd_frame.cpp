#include "kdes/frames/rgbd_frame.h"

#include <filesystem>
#include <fstream>
#include <opencv2/imgproc.hpp>
#include <sstream>

#include "kdes/frames/png_codec.h"

namespace kdes::frames {
namespace fs = std::filesystem;
namespace {

const unsigned char kPngSignature[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};

bool isPng(const std::vector<unsigned char>& b) {
  return b.size() >= 8 && std::equal(kPngSignature, kPngSignature + 8, b.begin());
}

// A complete PNG ends with an IEND chunk (length 0, "IEND", CRC AE 42 60 82). libpng
// decodes some truncated files without complaint (the missing rows come out black), so
// truncation is checked here.
bool hasPngEnd(const std::vector<unsigned char>& b) {
  static const unsigned char iend[12] = {0, 0, 0, 0, 'I', 'E', 'N', 'D', 0xAE, 0x42, 0x60, 0x82};
  return b.size() >= 8 + 12 && std::equal(iend, iend + 12, b.end() - 12);
}

cv::Mat decodeImage(const std::vector<unsigned char>& bytes, const std::string& what) {
  if (bytes.empty()) throw FrameError(FrameError::Kind::CorruptImage, what, "file is empty");
  if (isPng(bytes) && !hasPngEnd(bytes))
    throw FrameError(FrameError::Kind::CorruptImage, what, "truncated PNG (no IEND chunk at the end)");
  std::string error;
  cv::Mat img = decodePng(bytes, &error);
  if (img.data == nullptr) {
    throw FrameError(FrameError::Kind::CorruptImage, what,
                     isPng(bytes) ? "corrupt PNG (" + error + ")" : "not a decodable image (frames are PNG files)");
  }
  if (img.empty() || img.rows == 0 || img.cols == 0)
    throw FrameError(FrameError::Kind::EmptyImage, what, "image has zero width or height");
  return img;
}

std::string describeType(const cv::Mat& m) {
  const int depth = m.depth();
  const char* d = depth == CV_8U ? "8-bit" : depth == CV_16U ? "16-bit" : depth == CV_8S ? "8-bit signed"
                  : depth == CV_16S ? "16-bit signed" : depth == CV_32F ? "32-bit float" : "other";
  return std::string(d) + " with " + std::to_string(m.channels()) + " channel(s)";
}

}  // namespace

FramePaths FramePaths::forCrop(const std::string& dir, const std::string& stem) {
  const fs::path d(dir);
  FramePaths p;
  p.color = (d / (stem + "_crop.png")).string();
  p.depth = (d / (stem + "_depthcrop.png")).string();
  p.mask = (d / (stem + "_maskcrop.png")).string();
  p.location = (d / (stem + "_loc.txt")).string();
  return p;
}

namespace {

const char* fileTypeName(fs::file_type t) {
  switch (t) {
    case fs::file_type::directory: return "a directory";
    case fs::file_type::fifo: return "a named pipe";
    case fs::file_type::socket: return "a socket";
    case fs::file_type::block: return "a block device";
    case fs::file_type::character: return "a character device";
    default: return "not a regular file";
  }
}

// Is there anything at `path` (a file, a folder, a link, even a dangling one)? A
// genuinely absent optional file takes the documented fallback; anything present must be
// a readable regular file, so a dangling link is an error, not a silent fallback.
bool presentOrThrow(const std::string& path) {
  if (path.empty()) return false;
  std::error_code ec;
  const fs::file_status link = fs::symlink_status(path, ec);
  if (link.type() == fs::file_type::not_found || link.type() == fs::file_type::none) return false;
  if (fs::is_symlink(link) && !fs::exists(path, ec)) {
    std::error_code rec;
    const fs::path target = fs::read_symlink(path, rec);
    throw FrameError(FrameError::Kind::MissingFile, path,
                     "dangling symbolic link (its target " + (rec ? std::string("?") : target.string()) +
                         " does not exist)");
  }
  return true;
}

}  // namespace

std::vector<unsigned char> readFileBytes(const std::string& path) {
  std::error_code ec;
  const fs::file_status link = fs::symlink_status(path, ec);
  if (link.type() == fs::file_type::not_found || link.type() == fs::file_type::none)
    throw FrameError(FrameError::Kind::MissingFile, path, "file does not exist");
  presentOrThrow(path);  // a dangling link: named as such
  const fs::file_status st = fs::status(path, ec);
  if (st.type() == fs::file_type::directory)
    throw FrameError(FrameError::Kind::Unreadable, path, "is a directory, not a file");
  // Never open a pipe or a device (a read could block forever or never end).
  if (st.type() != fs::file_type::regular)
    throw FrameError(FrameError::Kind::Unreadable, path, std::string("is ") + fileTypeName(st.type()) + ", not a regular file");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw FrameError(FrameError::Kind::Unreadable, path, "cannot open file for reading");
  std::vector<unsigned char> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (in.bad()) throw FrameError(FrameError::Kind::Unreadable, path, "read error");
  return bytes;
}

cv::Mat decodeDepth(const std::vector<unsigned char>& bytes, const std::string& what) {
  cv::Mat img = decodeImage(bytes, what);
  if (img.type() == CV_16UC1) return img;
  if (img.channels() != 1)
    throw FrameError(FrameError::Kind::WrongType, what,
                     "depth map has " + std::to_string(img.channels()) +
                         " channels (a colour image?); expected 16-bit single-channel millimetres");
  throw FrameError(FrameError::Kind::WrongType, what,
                   "depth map is " + describeType(img) + "; expected 16-bit single-channel millimetres");
}

cv::Mat decodeColor(const std::vector<unsigned char>& bytes, const std::string& what) {
  cv::Mat img = decodeImage(bytes, what);
  if (img.type() == CV_8UC3) return img;
  if (img.type() == CV_8UC4) {
    cv::Mat bgr;
    cv::cvtColor(img, bgr, cv::COLOR_BGRA2BGR);
    return bgr;
  }
  throw FrameError(FrameError::Kind::WrongType, what,
                   "colour image is " + describeType(img) + "; expected 8-bit RGB");
}

cv::Mat decodeMask(const std::vector<unsigned char>& bytes, const std::string& what) {
  cv::Mat img = decodeImage(bytes, what);
  if (img.channels() != 1)
    throw FrameError(FrameError::Kind::WrongType, what,
                     "mask is " + describeType(img) + "; expected a single-channel image");
  // The dataset's masks are 1-bit PNGs holding 0/1; any non-zero value is the object.
  cv::Mat mask = img != 0;  // CV_8UC1, 0 or 255
  return mask;
}

cv::Point parseLocation(const std::string& text, const std::string& what) {
  // Accepts "x,y" with optional spaces and a trailing newline; both 1-based integers.
  std::istringstream in(text);
  long x = 0, y = 0;
  char comma = 0;
  if (!(in >> x) || !(in >> comma) || comma != ',' || !(in >> y))
    throw FrameError(FrameError::Kind::BadLocation, what,
                     "expected \"x,y\" (1-based crop top-left), got \"" + text.substr(0, 40) + "\"");
  std::string rest;
  in >> rest;
  if (!rest.empty())
    throw FrameError(FrameError::Kind::BadLocation, what, "unexpected text after \"x,y\": \"" + rest.substr(0, 40) + "\"");
  if (x < 1 || y < 1 || x > 100000 || y > 100000)
    throw FrameError(FrameError::Kind::BadLocation, what,
                     "crop top-left (" + std::to_string(x) + "," + std::to_string(y) + ") is not a 1-based pixel");
  return cv::Point(static_cast<int>(x - 1), static_cast<int>(y - 1));
}

RGBDFrame loadFrame(const FramePaths& paths) {
  RGBDFrame f;
  const std::string name = fs::path(paths.depth).filename().string();
  std::string stem;
  FrameFileKind kind;
  bool full = false;
  auto id = splitFrameFileName(name, stem, kind, full) ? parseFrameId(stem) : std::nullopt;
  if (!id)
    throw FrameError(FrameError::Kind::BadName, paths.depth,
                     "file name does not parse as <category>_<instance>_<video>_<frame>_depthcrop.png");
  f.id = *id;

  f.depth = decodeDepth(readFileBytes(paths.depth), paths.depth);
  if (cv::countNonZero(f.depth) == 0)
    throw FrameError(FrameError::Kind::NoDepth, paths.depth, "no valid depth (every pixel is 0)");
  if (presentOrThrow(paths.color)) {
    f.color = decodeColor(readFileBytes(paths.color), paths.color);
    if (f.color.size() != f.depth.size())
      throw FrameError(FrameError::Kind::SizeMismatch, paths.color,
                       "colour is " + std::to_string(f.color.cols) + "x" + std::to_string(f.color.rows) +
                           " but depth " + paths.depth + " is " + std::to_string(f.depth.cols) + "x" +
                           std::to_string(f.depth.rows));
  } else {
    f.warnings.push_back("no colour image (" + (paths.color.empty() ? std::string("none given") : paths.color) +
                         "): depth-only frame");
  }
  if (presentOrThrow(paths.mask)) {
    f.mask = decodeMask(readFileBytes(paths.mask), paths.mask);
    if (f.mask.size() != f.depth.size())
      throw FrameError(FrameError::Kind::SizeMismatch, paths.mask,
                       "mask is " + std::to_string(f.mask.cols) + "x" + std::to_string(f.mask.rows) +
                           " but depth " + paths.depth + " is " + std::to_string(f.depth.cols) + "x" +
                           std::to_string(f.depth.rows));
    cv::Mat valid = f.depth != 0;
    if (cv::countNonZero(valid & f.mask) == 0)
      throw FrameError(FrameError::Kind::NoDepth, paths.depth,
                       "no valid depth inside the mask " + paths.mask + " (" +
                           std::to_string(cv::countNonZero(f.mask)) + " mask pixels, all with depth 0)");
  } else {
    f.mask = f.depth != 0;
    f.warnings.push_back("no mask: using depth > 0 as the object mask");
  }
  if (presentOrThrow(paths.location)) {
    const auto bytes = readFileBytes(paths.location);
    f.top_left = parseLocation(std::string(bytes.begin(), bytes.end()), paths.location);
    f.has_location = true;
  } else {
    // Assume the crop is centred on the principal point of the 640x480 Kinect frame.
    f.top_left = cv::Point(320 - f.depth.cols / 2, 240 - f.depth.rows / 2);
    f.has_location = false;
    f.warnings.push_back("no _loc.txt: crop assumed centred on the principal point");
  }
  return f;
}

}  // namespace kdes::frames
