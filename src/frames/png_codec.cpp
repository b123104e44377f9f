#include "kdes/frames/png_codec.h"

#include <png.h>

#include <csetjmp>
#include <cstdint>
#include <cstring>
#include <stdexcept>

namespace kdes::frames {
namespace {

constexpr png_uint_32 kMaxSide = 16384;
constexpr std::uint64_t kMaxDecodedBytes = 256ull << 20;

struct MemoryReader {
  const unsigned char* data;
  std::size_t size, offset;
};

void readFromMemory(png_structp png, png_bytep out, png_size_t n) {
  auto* r = static_cast<MemoryReader*>(png_get_io_ptr(png));
  if (r->size - r->offset < n) png_error(png, "truncated PNG data");
  std::memcpy(out, r->data + r->offset, n);
  r->offset += n;
}

// libpng reports errors by longjmp back to the setjmp in decodePng/encodePng; the message
// is kept here (the error pointer) for the caller.
void onError(png_structp png, png_const_charp message) {
  auto* text = static_cast<std::string*>(png_get_error_ptr(png));
  if (text) *text = message;
  png_longjmp(png, 1);
}

void onWarning(png_structp, png_const_charp) {}

void appendToVector(png_structp png, png_bytep data, png_size_t n) {
  auto* out = static_cast<std::vector<unsigned char>*>(png_get_io_ptr(png));
  out->insert(out->end(), data, data + n);
}

void flushNothing(png_structp) {}

bool hostIsLittleEndian() {
  const std::uint16_t one = 1;
  unsigned char first;
  std::memcpy(&first, &one, 1);
  return first == 1;
}

}  // namespace

cv::Mat decodePng(const std::vector<unsigned char>& bytes, std::string* error) {
  std::string message;
  if (bytes.size() < 8 || png_sig_cmp(bytes.data(), 0, 8) != 0) {
    if (error) *error = "not a PNG image";
    return {};
  }
  png_structp png = png_create_read_struct(PNG_LIBPNG_VER_STRING, &message, onError, onWarning);
  png_infop info = png ? png_create_info_struct(png) : nullptr;
  if (!info) {
    png_destroy_read_struct(&png, nullptr, nullptr);
    if (error) *error = "out of memory";
    return {};
  }
  // Everything a longjmp may leave half-done lives outside this frame's registers.
  MemoryReader reader{bytes.data(), bytes.size(), 0};
  cv::Mat image;
  std::vector<png_bytep> rows;
  if (setjmp(png_jmpbuf(png))) {
    png_destroy_read_struct(&png, &info, nullptr);
    if (error) *error = message.empty() ? "corrupt PNG" : message;
    return {};
  }
  png_set_read_fn(png, &reader, readFromMemory);
  png_read_info(png, info);
  png_uint_32 width = 0, height = 0;
  int bit_depth = 0, color_type = 0;
  png_get_IHDR(png, info, &width, &height, &bit_depth, &color_type, nullptr, nullptr, nullptr);
  if (width == 0 || height == 0) png_error(png, "image has zero width or height");
  // Frames are crops of 640 x 480 images; a header claiming gigapixels is refused before
  // anything is allocated (at most 16384 x 16384 and 256 MiB decoded).
  if (width > kMaxSide || height > kMaxSide ||
      static_cast<std::uint64_t>(width) * height * 8 > kMaxDecodedBytes)
    png_error(png, "image too large");
  if (color_type == PNG_COLOR_TYPE_PALETTE) png_set_palette_to_rgb(png);
  if (color_type == PNG_COLOR_TYPE_GRAY && bit_depth < 8) png_set_expand_gray_1_2_4_to_8(png);
  // A tRNS chunk becomes alpha on colour and palette images; OpenCV ignores it on grey ones.
  if (png_get_valid(png, info, PNG_INFO_tRNS) != 0 && color_type != PNG_COLOR_TYPE_GRAY) png_set_tRNS_to_alpha(png);
  const bool grey_with_alpha = color_type == PNG_COLOR_TYPE_GRAY_ALPHA;
  if (grey_with_alpha) png_set_gray_to_rgb(png);
  if (bit_depth == 16 && hostIsLittleEndian()) png_set_swap(png);
  if (color_type & (PNG_COLOR_MASK_COLOR | PNG_COLOR_MASK_PALETTE) || grey_with_alpha) png_set_bgr(png);
  png_set_interlace_handling(png);
  png_read_update_info(png, info);
  const int channels = png_get_channels(png, info);
  const int depth = png_get_bit_depth(png, info) == 16 ? CV_16U : CV_8U;
  if (channels == 2) png_error(png, "unexpected two-channel result");
  image.create(static_cast<int>(height), static_cast<int>(width), CV_MAKETYPE(depth, channels));
  rows.resize(height);
  for (png_uint_32 y = 0; y < height; ++y) rows[y] = image.ptr<png_byte>(static_cast<int>(y));
  png_read_image(png, rows.data());
  png_read_end(png, nullptr);
  png_destroy_read_struct(&png, &info, nullptr);
  return image;
}

std::vector<unsigned char> encodePng(const cv::Mat& image) {
  const int channels = image.channels();
  if ((image.depth() != CV_8U && image.depth() != CV_16U) || (channels != 1 && channels != 3 && channels != 4) ||
      image.empty())
    throw std::invalid_argument("encodePng: expected a non-empty 8- or 16-bit image of 1, 3 or 4 channels");
  std::string message;
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, &message, onError, onWarning);
  png_infop info = png ? png_create_info_struct(png) : nullptr;
  if (!info) {
    png_destroy_write_struct(&png, nullptr);
    throw std::runtime_error("encodePng: out of memory");
  }
  std::vector<unsigned char> out;
  std::vector<png_bytep> rows;
  if (setjmp(png_jmpbuf(png))) {
    png_destroy_write_struct(&png, &info);
    throw std::runtime_error("encodePng: " + message);
  }
  png_set_write_fn(png, &out, appendToVector, flushNothing);
  png_set_compression_level(png, 1);
  const int color_type = channels == 1 ? PNG_COLOR_TYPE_GRAY
                         : channels == 3 ? PNG_COLOR_TYPE_RGB
                                         : PNG_COLOR_TYPE_RGB_ALPHA;
  png_set_IHDR(png, info, static_cast<png_uint_32>(image.cols), static_cast<png_uint_32>(image.rows),
               image.depth() == CV_16U ? 16 : 8, color_type, PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT,
               PNG_FILTER_TYPE_DEFAULT);
  png_write_info(png, info);
  if (channels > 1) png_set_bgr(png);
  if (image.depth() == CV_16U && hostIsLittleEndian()) png_set_swap(png);
  rows.resize(static_cast<std::size_t>(image.rows));
  for (int y = 0; y < image.rows; ++y) rows[static_cast<std::size_t>(y)] = const_cast<png_bytep>(image.ptr<png_byte>(y));
  png_write_image(png, rows.data());
  png_write_end(png, nullptr);
  png_destroy_write_struct(&png, &info);
  return out;
}

}  // namespace kdes::frames
