#include "io/png.h"

#include <cerrno>
#include <cstring>
#include <fstream>
#include <iterator>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "io/detail/atomic_write.h"
#include "io/error.h"

namespace breathcam {

namespace {

std::vector<uint8_t> read_bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) fail(path, std::string("cannot open image: ") + std::strerror(errno));
  std::vector<uint8_t> bytes((std::istreambuf_iterator<char>(in)),
                             std::istreambuf_iterator<char>());
  if (bytes.empty()) fail(path, "image file is empty");
  return bytes;
}

bool is_png(const std::vector<uint8_t>& b) {
  static const uint8_t sig[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  return b.size() >= 8 && std::memcmp(b.data(), sig, 8) == 0;
}

// PNG files end with an IEND chunk; a file cut short lacks it. libpng may
// otherwise hand back a partly decoded image without complaint.
bool has_png_end(const std::vector<uint8_t>& b) {
  static const uint8_t iend[8] = {'I', 'E', 'N', 'D', 0xAE, 0x42, 0x60, 0x82};
  return b.size() >= 20 && std::memcmp(b.data() + b.size() - 8, iend, 8) == 0;
}

std::string describe(const cv::Mat& m) {
  const int depth = m.depth();
  const char* bits = depth == CV_8U ? "8-bit" : depth == CV_16U ? "16-bit" : "non-integer";
  return std::string(bits) + " " + std::to_string(m.channels()) + "-channel";
}

cv::Mat decode_png(const std::string& path, const std::vector<uint8_t>& bytes) {
  if (!is_png(bytes)) fail(path, "not a PNG file (bad signature)");
  if (!has_png_end(bytes)) fail(path, "truncated PNG (no IEND chunk at the end of the file)");
  cv::Mat m = cv::imdecode(bytes, cv::IMREAD_UNCHANGED);
  if (m.empty()) fail(path, "corrupt PNG: cannot decode");
  return m;
}

void check_size(const std::string& path, const cv::Mat& m, int w, int h) {
  if ((w > 0 && m.cols != w) || (h > 0 && m.rows != h))
    fail(path, "expected " + std::to_string(w) + "×" + std::to_string(h) + ", got " +
                   std::to_string(m.cols) + "×" + std::to_string(m.rows));
}

std::string encode_png(const cv::Mat& m, int compression) {
  std::vector<uint8_t> buf;
  if (!cv::imencode(".png", m, buf, {cv::IMWRITE_PNG_COMPRESSION, compression}))
    throw Error("PNG encoding failed");
  return std::string(buf.begin(), buf.end());
}

cv::Mat depth_mat(const DepthImage& image) {
  return cv::Mat(image.height, image.width, CV_16UC1, const_cast<uint16_t*>(image.mm.data()));
}

cv::Mat grey_mat(const GreyImage& image) {
  if (image.bits == 16)
    return cv::Mat(image.height, image.width, CV_16UC1, const_cast<uint16_t*>(image.values.data()));
  cv::Mat m(image.height, image.width, CV_8UC1);
  for (int v = 0; v < image.height; ++v)
    for (int u = 0; u < image.width; ++u)
      m.at<uint8_t>(v, u) = static_cast<uint8_t>(
          std::min<uint16_t>(255, image.values[static_cast<size_t>(v) * image.width + u]));
  return m;
}

}  // namespace

DepthImage read_depth_png(const std::string& path, int expected_width, int expected_height) {
  const cv::Mat m = decode_png(path, read_bytes(path));
  if (m.type() != CV_16UC1)
    fail(path, "depth must be a 16-bit single-channel PNG (millimetres), got " + describe(m));
  check_size(path, m, expected_width, expected_height);
  DepthImage img;
  img.width = m.cols;
  img.height = m.rows;
  img.mm.resize(static_cast<size_t>(m.cols) * m.rows);
  for (int v = 0; v < m.rows; ++v)
    std::memcpy(img.mm.data() + static_cast<size_t>(v) * m.cols, m.ptr<uint16_t>(v),
                sizeof(uint16_t) * m.cols);
  return img;
}

GreyImage read_grey_png(const std::string& path, int expected_width, int expected_height) {
  const cv::Mat m = decode_png(path, read_bytes(path));
  if (m.channels() != 1 || (m.depth() != CV_8U && m.depth() != CV_16U))
    fail(path, "IR must be an 8- or 16-bit single-channel PNG, got " + describe(m));
  check_size(path, m, expected_width, expected_height);
  GreyImage img;
  img.width = m.cols;
  img.height = m.rows;
  img.bits = m.depth() == CV_8U ? 8 : 16;
  img.values.resize(static_cast<size_t>(m.cols) * m.rows);
  for (int v = 0; v < m.rows; ++v)
    for (int u = 0; u < m.cols; ++u)
      img.values[static_cast<size_t>(v) * m.cols + u] =
          img.bits == 8 ? m.at<uint8_t>(v, u) : m.at<uint16_t>(v, u);
  return img;
}

ColorImage read_color_image(const std::string& path, int expected_width, int expected_height) {
  const auto bytes = read_bytes(path);
  if (is_png(bytes) && !has_png_end(bytes))
    fail(path, "truncated PNG (no IEND chunk at the end of the file)");
  cv::Mat m = cv::imdecode(bytes, cv::IMREAD_UNCHANGED);
  if (m.empty()) fail(path, "corrupt or unsupported image: cannot decode");
  if (m.depth() != CV_8U || (m.channels() != 3 && m.channels() != 4))
    fail(path, "colour must be an 8-bit RGB image, got " + describe(m));
  check_size(path, m, expected_width, expected_height);
  ColorImage img;
  img.width = m.cols;
  img.height = m.rows;
  img.rgb.resize(static_cast<size_t>(m.cols) * m.rows * 3);
  const int ch = m.channels();
  for (int v = 0; v < m.rows; ++v) {
    const uint8_t* row = m.ptr<uint8_t>(v);
    for (int u = 0; u < m.cols; ++u) {
      uint8_t* out = &img.rgb[(static_cast<size_t>(v) * m.cols + u) * 3];
      out[0] = row[u * ch + 2];  // OpenCV stores BGR
      out[1] = row[u * ch + 1];
      out[2] = row[u * ch + 0];
    }
  }
  return img;
}

std::string depth_png_bytes(const DepthImage& image, int compression) {
  return encode_png(depth_mat(image), compression);
}

std::string grey_png_bytes(const GreyImage& image, int compression) {
  return encode_png(grey_mat(image), compression);
}

void write_depth_png(const std::string& path, const DepthImage& image, int compression) {
  detail::atomic_write(path, depth_png_bytes(image, compression));
}

void write_grey_png(const std::string& path, const GreyImage& image, int compression) {
  detail::atomic_write(path, grey_png_bytes(image, compression));
}

}  // namespace breathcam
