#include "sim/ir.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <memory>
#include <mutex>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "sim/rng.h"

namespace breathcam::sim {

namespace {

constexpr float kPaper = 0.90f, kInk = 0.06f;
constexpr float kAlbedo[] = {0.45f /*mattress*/, 0.35f /*bed*/, 0.25f /*floor*/, 0.55f /*torso*/,
                             0.55f /*head*/};

// The printed board, drawn once per board and resolution and shared.
std::shared_ptr<const BoardImage> board_image(const Board& b, double px_per_m) {
  static std::mutex mu;
  static std::map<std::tuple<int, int, double, double, std::string, double>,
                  std::shared_ptr<const BoardImage>>
      cache;
  std::lock_guard<std::mutex> lock(mu);
  auto key = std::make_tuple(b.squares_x, b.squares_y, b.square_length_m, b.marker_length_m,
                             b.dictionary, px_per_m);
  auto& slot = cache[key];
  if (!slot) slot = std::make_shared<BoardImage>(draw_board(b, px_per_m));
  return slot;
}

// Reflectance of the mattress top at board coordinates (bx, by), metres.
float plane_albedo(const BoardImage* img, double margin, double bx, double by) {
  if (!img) return kAlbedo[kMattressTop];
  const double w = img->width / img->px_per_m, h = img->height / img->px_per_m;
  if (bx < -margin || by < -margin || bx > w + margin || by > h + margin)
    return kAlbedo[kMattressTop];
  if (bx < 0 || by < 0 || bx >= w || by >= h) return kPaper;
  // Bilinear lookup at pixel centres.
  const double fu = bx * img->px_per_m - 0.5, fv = by * img->px_per_m - 0.5;
  const int u0 = std::clamp(static_cast<int>(std::floor(fu)), 0, img->width - 2);
  const int v0 = std::clamp(static_cast<int>(std::floor(fv)), 0, img->height - 2);
  const double a = std::clamp(fu - u0, 0.0, 1.0), b = std::clamp(fv - v0, 0.0, 1.0);
  auto px = [&](int u, int v) {
    return img->pixels[static_cast<size_t>(v) * img->width + u] / 255.0;
  };
  const double g = (1 - a) * (1 - b) * px(u0, v0) + a * (1 - b) * px(u0 + 1, v0) +
                   (1 - a) * b * px(u0, v0 + 1) + a * b * px(u0 + 1, v0 + 1);
  return static_cast<float>(kInk + (kPaper - kInk) * g);
}

}  // namespace

GreyImage render_ir(const DepthRender& clean, const Scene& scene, const SimCamera& cam,
                    const IrModel& model, uint64_t seed) {
  const Intrinsics& K = cam.intrinsics;
  const int W = clean.width, H = clean.height;
  std::shared_ptr<const BoardImage> board;
  if (scene.spec().board) board = board_image(*scene.spec().board, model.board_px_per_m);
  const Eigen::Isometry3d cam_to_world = cam.world_to_camera.inverse();
  const Eigen::Matrix3d R = cam_to_world.linear();
  const Eigen::Vector3d C = cam_to_world.translation();
  const int S = std::max(1, model.supersample);

  cv::Mat img(H, W, CV_32F, cv::Scalar(0));
  for (int v = 0; v < H; ++v) {
    for (int u = 0; u < W; ++u) {
      const size_t p = static_cast<size_t>(v) * W + u;
      if (clean.face[p] < 0) continue;
      const int face = clean.face[p];
      const uint8_t mat = clean.materials[face];
      const Eigen::Vector3f& n = clean.normals[face];
      const Eigen::Vector3d ray = pixel_ray(K, u, v);
      const double cos_t = std::abs(n.cast<double>().dot(ray));
      const double r = clean.z[p] / ray.z();
      double albedo = kAlbedo[std::min<int>(mat, 4)];
      if (mat == kMattressTop) {
        // Integrate the board pattern over the pixel: S×S rays onto z = 0.
        double sum = 0;
        for (int i = 0; i < S; ++i)
          for (int j = 0; j < S; ++j) {
            const double su = u - 0.5 + (j + 0.5) / S, sv = v - 0.5 + (i + 0.5) / S;
            const Eigen::Vector3d d =
                R * Eigen::Vector3d((su - K.cx) / K.fx, (sv - K.cy) / K.fy, 1.0);
            const double s = -C.z() / d.z();
            const Eigen::Vector3d w = C + s * d;
            sum += plane_albedo(board.get(), scene.spec().board_margin_m, w.x(), -w.y());
          }
        albedo = sum / (S * S);
      }
      img.at<float>(v, u) = static_cast<float>(model.gain * albedo / kPaper * cos_t / (r * r));
    }
  }
  if (model.blur_sigma_px > 0) cv::GaussianBlur(img, img, cv::Size(0, 0), model.blur_sigma_px);
  FastRng rng(seed);
  GreyImage out;
  out.width = W;
  out.height = H;
  out.bits = 8;
  out.values.resize(static_cast<size_t>(W) * H);
  for (int v = 0; v < H; ++v)
    for (int u = 0; u < W; ++u) {
      const double g = img.at<float>(v, u) + model.noise_sigma * rng.normal();
      out.values[static_cast<size_t>(v) * W + u] =
          static_cast<uint16_t>(std::clamp(std::round(g), 0.0, 255.0));
    }
  return out;
}

}  // namespace breathcam::sim
