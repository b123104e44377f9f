// frames/png_codec: libpng decoding and encoding with OpenCV's conventions. Every
// colour type, bit depth, transparency and interlacing is written with libpng itself and
// decoded by both decodePng and cv::imdecode(IMREAD_UNCHANGED), which must agree
// exactly (type, size and every byte); the real frames of the shared sample too.
#include <gtest/gtest.h>
#include <png.h>
#include <zlib.h>

#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <random>

#include "kdes/frames/png_codec.h"
#include "kdes/frames/rgbd_frame.h"
#include "test_utils.h"

namespace fs = std::filesystem;
using kdes::frames::decodePng;
using kdes::frames::encodePng;

namespace {

struct PngSpec {
  int color_type, bit_depth;
  bool trns, interlaced;
};

void append(png_structp png, png_bytep d, png_size_t n) {
  auto* out = static_cast<std::vector<unsigned char>*>(png_get_io_ptr(png));
  out->insert(out->end(), d, d + n);
}

// A 13 x 7 image of seeded random samples written with libpng directly, so that the
// encoder under test plays no part. Rows are packed as PNG stores them (big-endian 16-bit,
// sub-byte samples packed), which libpng takes as is.
std::vector<unsigned char> writeRawPng(const PngSpec& s, unsigned seed) {
  const int w = 13, h = 7;
  const int channels = s.color_type == PNG_COLOR_TYPE_GRAY ? 1
                       : s.color_type == PNG_COLOR_TYPE_GRAY_ALPHA ? 2
                       : s.color_type == PNG_COLOR_TYPE_RGB ? 3
                       : s.color_type == PNG_COLOR_TYPE_RGB_ALPHA ? 4 : 1;
  const int row_bytes = (w * channels * s.bit_depth + 7) / 8;
  std::mt19937 rng(seed);
  std::vector<std::vector<png_byte>> rows(h, std::vector<png_byte>(static_cast<std::size_t>(row_bytes)));
  const int palette_size = s.bit_depth == 1 ? 2 : s.bit_depth == 2 ? 4 : 5;
  for (auto& r : rows)
    for (auto& b : r) {
      b = static_cast<png_byte>(rng());
      if (s.color_type == PNG_COLOR_TYPE_PALETTE && s.bit_depth == 8) b = static_cast<png_byte>(b % palette_size);
    }
  if (s.color_type == PNG_COLOR_TYPE_PALETTE && s.bit_depth < 8)  // indices below palette_size
    for (auto& r : rows)
      for (auto& b : r) b &= s.bit_depth == 1 ? 0xFF : s.bit_depth == 2 ? 0x55 : 0x33;  // < 2 / 2 / 4
  std::vector<unsigned char> out;
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, nullptr);
  png_infop info = png_create_info_struct(png);
  if (setjmp(png_jmpbuf(png))) {
    png_destroy_write_struct(&png, &info);
    ADD_FAILURE() << "libpng failed to write the test image";
    return {};
  }
  png_set_write_fn(png, &out, append, nullptr);
  png_set_IHDR(png, info, w, h, s.bit_depth, s.color_type, s.interlaced ? PNG_INTERLACE_ADAM7 : PNG_INTERLACE_NONE,
               PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
  png_color palette[5] = {{10, 20, 30}, {200, 0, 7}, {0, 255, 128}, {90, 90, 90}, {1, 2, 3}};
  png_byte alphas[5] = {255, 0, 128, 7, 255};
  png_color_16 trans_color{};
  if (s.color_type == PNG_COLOR_TYPE_PALETTE) png_set_PLTE(png, info, palette, palette_size);
  if (s.trns) {
    if (s.color_type == PNG_COLOR_TYPE_PALETTE) {
      png_set_tRNS(png, info, alphas, palette_size, nullptr);
    } else {
      trans_color.gray = 1, trans_color.red = 1, trans_color.green = 2, trans_color.blue = 3;
      png_set_tRNS(png, info, nullptr, 0, &trans_color);
    }
  }
  png_write_info(png, info);
  std::vector<png_bytep> ptrs;
  for (auto& r : rows) ptrs.push_back(r.data());
  png_write_image(png, ptrs.data());
  png_write_end(png, nullptr);
  png_destroy_write_struct(&png, &info);
  return out;
}

void expectSameMat(const cv::Mat& a, const cv::Mat& b, const std::string& what) {
  ASSERT_FALSE(b.empty()) << what << ": OpenCV failed";
  ASSERT_FALSE(a.empty()) << what << ": decodePng failed";
  ASSERT_EQ(a.type(), b.type()) << what;
  ASSERT_EQ(a.size(), b.size()) << what;
  EXPECT_EQ(cv::norm(a, b, cv::NORM_INF), 0.0) << what;
}

}  // namespace

TEST(PngCodec, EveryColourTypeAndDepthDecodesAsOpenCV) {
  struct Kind {
    int color_type;
    std::vector<int> depths;
  };
  const Kind kinds[] = {{PNG_COLOR_TYPE_GRAY, {1, 2, 4, 8, 16}},
                        {PNG_COLOR_TYPE_GRAY_ALPHA, {8, 16}},
                        {PNG_COLOR_TYPE_RGB, {8, 16}},
                        {PNG_COLOR_TYPE_RGB_ALPHA, {8, 16}},
                        {PNG_COLOR_TYPE_PALETTE, {1, 2, 4, 8}}};
  int checked = 0;
  for (const Kind& k : kinds)
    for (int depth : k.depths)
      for (bool trns : {false, true})
        for (bool interlaced : {false, true}) {
          if (trns && (k.color_type & PNG_COLOR_MASK_ALPHA)) continue;  // tRNS is not allowed there
          const PngSpec spec{k.color_type, depth, trns, interlaced};
          const std::vector<unsigned char> bytes = writeRawPng(spec, static_cast<unsigned>(checked + 1));
          const std::string what = "colour type " + std::to_string(k.color_type) + ", " + std::to_string(depth) +
                                   " bits" + (trns ? ", tRNS" : "") + (interlaced ? ", interlaced" : "");
          std::string error;
          expectSameMat(decodePng(bytes, &error), cv::imdecode(bytes, cv::IMREAD_UNCHANGED), what + " " + error);
          ++checked;
        }
  EXPECT_EQ(checked, 52);
}

TEST(PngCodec, EncodeRoundTripsThroughOpenCV) {
  cv::RNG rng(7);
  for (int type : {CV_8UC1, CV_8UC3, CV_8UC4, CV_16UC1, CV_16UC3}) {
    cv::Mat m(9, 11, type);
    rng.fill(m, cv::RNG::UNIFORM, 0, CV_MAT_DEPTH(type) == CV_16U ? 65536 : 256);
    const std::vector<unsigned char> bytes = encodePng(m);
    expectSameMat(cv::imdecode(bytes, cv::IMREAD_UNCHANGED), m, "OpenCV decoding encodePng, type " + std::to_string(type));
    expectSameMat(decodePng(bytes), m, "decodePng decoding encodePng, type " + std::to_string(type));
  }
  EXPECT_THROW(encodePng(cv::Mat(3, 3, CV_32FC1)), std::invalid_argument);
  EXPECT_THROW(encodePng(cv::Mat()), std::invalid_argument);
}

TEST(PngCodec, BadBytesAreReportedNotDecoded) {
  std::string error;
  EXPECT_TRUE(decodePng({1, 2, 3}, &error).empty());
  EXPECT_EQ(error, "not a PNG image");
  std::vector<unsigned char> bytes = encodePng(cv::Mat(20, 20, CV_16UC1, cv::Scalar(1234)));
  std::vector<unsigned char> truncated(bytes.begin(), bytes.begin() + static_cast<long>(bytes.size() / 2));
  EXPECT_TRUE(decodePng(truncated, &error).empty());
  EXPECT_FALSE(error.empty());
  // A header claiming 20000 x 20000 is refused before anything is allocated.
  std::vector<unsigned char> huge = encodePng(cv::Mat(1, 1, CV_8UC1, cv::Scalar(7)));
  const unsigned char side[4] = {0x00, 0x00, 0x4E, 0x20};  // 20000, big-endian
  std::copy(side, side + 4, huge.begin() + 16);             // IHDR width
  std::copy(side, side + 4, huge.begin() + 20);             // IHDR height
  const std::uint32_t crc = static_cast<std::uint32_t>(::crc32(0, huge.data() + 12, 17));  // "IHDR" + 13 bytes
  for (int i = 0; i < 4; ++i) huge[29 + static_cast<std::size_t>(i)] = static_cast<unsigned char>(crc >> (24 - 8 * i));
  error.clear();
  EXPECT_TRUE(decodePng(huge, &error).empty());
  EXPECT_EQ(error, "image too large");
  bytes[bytes.size() / 2] ^= 0xFF;  // a flipped byte in the image data: its CRC fails
  error.clear();
  EXPECT_TRUE(decodePng(bytes, &error).empty());
  EXPECT_FALSE(error.empty());
}

TEST(PngCodec, RealFramesDecodeAsOpenCV) {
  const fs::path root = kdes::test::sharedData("rgbd-object-sample");
  KDES_REQUIRE_PATH(root);
  int checked = 0;
  for (const auto& e : fs::recursive_directory_iterator(root)) {
    if (e.path().extension() != ".png") continue;
    const std::vector<unsigned char> bytes = kdes::frames::readFileBytes(e.path().string());
    expectSameMat(decodePng(bytes), cv::imdecode(bytes, cv::IMREAD_UNCHANGED), e.path().string());
    ++checked;
  }
  EXPECT_GE(checked, 1000);  // colour, depth and mask crops of every frame
}
