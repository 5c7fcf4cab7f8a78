#include "calib/board_alignment.h"

#include <ceres/ceres.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <string>

#include <opencv2/imgproc.hpp>

#include "calib/board_geometry.h"
#include "calib/board_pattern.h"
#include "io/error.h"
#include "io/pinhole.h"

namespace breathcam {

namespace {

// Smooth black and white levels across the board: quadratic in the image.
constexpr int kShadingTerms = 6;
constexpr int kPhotometric = 2 * kShadingTerms;
// Solver parameters: rotation (mrad) and translation (mm) in the camera
// frame, the blur σ (px), and the markers' layout scale against the square
// grid (per mille: a print, or OpenCV's own drawing, can place the markers a
// drawing pixel off while the grid is what the board file gives). Units
// chosen so that a unit moves the image by a fraction of a pixel to a few.
constexpr int kParams = 8;
constexpr double kSteps[kParams] = {0.1, 0.1, 0.1, 0.1, 0.1, 0.1, 0.02, 0.3};

struct Model {
  const BoardPattern* pattern = nullptr;
  Eigen::Isometry3d pose0;
  Eigen::Vector3d centre =
      Eigen::Vector3d::Zero();  // the board's centre through pose0, camera frame
  int subsamples = 3;
  int params = kParams;               // kParams − 1 without the markers' layout scale
  double max_blur = 1.7;              // px: the rendered support round the fitted pixels holds it
  int box_w = 0, box_h = 0;           // the rendered box's size
  std::vector<int> render_pixels;     // indices into the box: fitted and their blur support
  std::vector<Eigen::Vector3f> rays;  // per rendered pixel and sub-sample, camera frame
  std::vector<int> fit_pixels;        // indices into the box
  std::vector<double> observed;       // per fitted pixel
  Eigen::MatrixXd shading;            // per fitted pixel: the shading terms

  // pose0, then a rotation Exp(ω) about the board's centre c and a shift τ,
  // in the camera frame. Turning about the board's centre, not the camera's,
  // keeps the rotation from moving the board across the image (which the
  // shift does): the two are nearly independent, and the solver converges.
  Eigen::Isometry3d pose(const double* x) const {
    const Eigen::Vector3d w(x[0] * 1e-3, x[1] * 1e-3, x[2] * 1e-3);
    const double a = w.norm();
    const Eigen::Matrix3d R =
        a > 0 ? Eigen::AngleAxisd(a, w / a).toRotationMatrix() : Eigen::Matrix3d::Identity();
    Eigen::Isometry3d T = pose0;
    T.linear() = R * pose0.linear();
    T.translation() =
        R * (pose0.translation() - centre) + centre + Eigen::Vector3d(x[3], x[4], x[5]) * 1e-3;
    return T;
  }

  // The pattern as the camera would see it through `x`, per fitted pixel, blurred.
  cv::Mat render(const double* x) const {
    const Eigen::Isometry3d T = pose(x);
    const Eigen::Matrix3f Rt = T.linear().transpose().cast<float>();
    const Eigen::Vector3f C = (-(T.linear().transpose() * T.translation())).cast<float>();
    cv::Mat img(box_h, box_w, CV_32F, cv::Scalar(1.0f));
    const int S2 = subsamples * subsamples;
    const double marker_scale = 1 + x[7] * 1e-3;
    const int n = static_cast<int>(render_pixels.size());
#pragma omp parallel for schedule(static)
    for (int k = 0; k < n; ++k) {
      float sum = 0;
      for (int s = 0; s < S2; ++s) {
        const Eigen::Vector3f d = Rt * rays[static_cast<size_t>(k) * S2 + s];
        if (d.z() >= 0) {
          sum += 1.0f;
          continue;
        }
        const float t = -C.z() / d.z();
        sum += pattern->albedo(C.x() + t * d.x(), -(C.y() + t * d.y()), marker_scale);
      }
      const int i = render_pixels[k];
      img.at<float>(i / box_w, i % box_w) = sum / S2;
    }
    const double sigma = std::clamp(x[6], 0.1, max_blur);
    const int half = std::max(1, static_cast<int>(std::ceil(3.5 * sigma)));
    cv::GaussianBlur(img, img, cv::Size(2 * half + 1, 2 * half + 1), sigma, sigma,
                     cv::BORDER_REPLICATE);
    return img;
  }

  // Residuals after the best smooth black and white levels; fills `levels` if given.
  void residuals(const double* x, double* r, Eigen::VectorXd* levels = nullptr) const {
    const cv::Mat img = render(x);
    const int n = static_cast<int>(fit_pixels.size());
    Eigen::MatrixXd A(n, kPhotometric);
    for (int k = 0; k < n; ++k) {
      const double p = img.at<float>(fit_pixels[k] / box_w, fit_pixels[k] % box_w);
      A.block<1, kShadingTerms>(k, 0) = shading.row(k);
      A.block<1, kShadingTerms>(k, kShadingTerms) = p * shading.row(k);
    }
    const Eigen::Map<const Eigen::VectorXd> b(observed.data(), n);
    const Eigen::VectorXd c = (A.transpose() * A).ldlt().solve(A.transpose() * b);
    Eigen::Map<Eigen::VectorXd>(r, n) = b - A * c;
    if (levels) *levels = c;
  }
};

class AlignmentCost : public ceres::CostFunction {
 public:
  explicit AlignmentCost(const Model& m) : m_(m) {
    set_num_residuals(static_cast<int>(m.fit_pixels.size()));
    mutable_parameter_block_sizes()->push_back(m.params);
  }
  bool Evaluate(double const* const* p, double* residuals, double** jacobians) const override {
    std::vector<double> x0(kParams, 0.0);
    std::copy(p[0], p[0] + m_.params, x0.begin());
    m_.residuals(x0.data(), residuals);
    if (!jacobians || !jacobians[0]) return true;
    // Central differences with steps that move the image by a few
    // hundredths of a pixel: wide enough to span many of the model's kinks
    // (bilinear pattern, finite sub-samples), narrow against the blur.
    const int n = num_residuals();
    std::vector<double> plus(n), minus(n), x(kParams, 0.0);
    std::copy(p[0], p[0] + m_.params, x.begin());
    for (int j = 0; j < m_.params; ++j) {
      const double h = kSteps[j];
      x[j] = p[0][j] + h;
      m_.residuals(x.data(), plus.data());
      x[j] = p[0][j] - h;
      m_.residuals(x.data(), minus.data());
      x[j] = p[0][j];
      for (int k = 0; k < n; ++k) jacobians[0][k * m_.params + j] = (plus[k] - minus[k]) / (2 * h);
    }
    return true;
  }

 private:
  const Model& m_;
};

// Least squares from x (updated in place).
void solve(const Model& model, double* x, int max_iterations) {
  ceres::Problem problem;
  problem.AddResidualBlock(new AlignmentCost(model), nullptr, x);
  ceres::Solver::Options so;
  so.linear_solver_type = ceres::DENSE_QR;
  so.max_num_iterations = max_iterations;
  so.function_tolerance = 1e-8;
  so.parameter_tolerance = 1e-6;
  so.logging_type = ceres::SILENT;
  ceres::Solver::Summary summary;
  ceres::Solve(so, &problem, &summary);
}

double rotation_angle(const Eigen::Matrix3d& a, const Eigen::Matrix3d& b) {
  return Eigen::AngleAxisd(a * b.transpose()).angle();
}

}  // namespace

BoardAlignment align_board(const MeanImage& image, const Intrinsics& K, const Board& board,
                           const Eigen::Isometry3d& world_to_camera0,
                           const BoardAlignmentOptions& o) {
  if (image.width != K.width || image.height != K.height)
    throw Error("board alignment: image is " + std::to_string(image.width) + "×" +
                std::to_string(image.height) + ", intrinsics " + std::to_string(K.width) + "×" +
                std::to_string(K.height));
  const BoardPattern pattern = make_board_pattern(board, o.pattern_px_per_m);
  const double W = board.squares_x * board.square_length_m,
               H = board.squares_y * board.square_length_m;

  // Pixels whose centre sees the printed area, through the starting pose.
  const Eigen::Isometry3d cam_to_world = world_to_camera0.inverse();
  const Eigen::Vector3d C = cam_to_world.translation();
  cv::Mat on_board(K.height, K.width, CV_8U, cv::Scalar(0));
  cv::Mat square_of(K.height, K.width, CV_16U, cv::Scalar(0));  // the board square each pixel sees
  for (int v = 0; v < K.height; ++v)
    for (int u = 0; u < K.width; ++u) {
      const Eigen::Vector3d d = cam_to_world.linear() * unproject(K, u, v);
      if (d.z() >= 0) continue;
      const Eigen::Vector3d X = C + d * (-C.z() / d.z());
      if (X.x() > 0 && X.x() < W && -X.y() > 0 && -X.y() < H) {
        on_board.at<uint8_t>(v, u) = 1;
        const int i =
            std::min(board.squares_x - 1, static_cast<int>(X.x() / board.square_length_m));
        const int j =
            std::min(board.squares_y - 1, static_cast<int>(-X.y() / board.square_length_m));
        square_of.at<uint16_t>(v, u) = static_cast<uint16_t>(j * board.squares_x + i);
      }
    }
  cv::Mat fit_mask;
  const int m = std::max(1, o.edge_margin_px);
  cv::erode(on_board, fit_mask, cv::getStructuringElement(cv::MORPH_RECT, {2 * m + 1, 2 * m + 1}),
            {-1, -1}, 1, cv::BORDER_CONSTANT, cv::Scalar(0));
  const cv::Rect box = cv::boundingRect(on_board);
  if (!o.fit_markers) {
    // Leave out the markers and the pixels next to them (through pose0):
    // the fit rests on the square grid, which the board file gives exactly.
    cv::Mat near(K.height, K.width, CV_8U, cv::Scalar(0));
    for (int v = box.y; v < box.y + box.height; ++v)
      for (int u = box.x; u < box.x + box.width; ++u) {
        if (!fit_mask.at<uint8_t>(v, u)) continue;
        for (int k = 0; k < 9 && !near.at<uint8_t>(v, u); ++k) {
          const Eigen::Vector3d d =
              cam_to_world.linear() * unproject(K, u + (k % 3 - 1) / 3.0, v + (k / 3 - 1) / 3.0);
          if (d.z() >= 0) continue;
          const Eigen::Vector3d X = C + d * (-C.z() / d.z());
          if (pattern.near_marker(X.x(), -X.y(), 0)) near.at<uint8_t>(v, u) = 1;
        }
      }
    const int g = std::max(0, o.marker_margin_px);
    cv::dilate(near, near, cv::getStructuringElement(cv::MORPH_RECT, {2 * g + 1, 2 * g + 1}));
    fit_mask.setTo(0, near);
  }
  if (cv::countNonZero(fit_mask) < 200)
    throw Error("board alignment: only " + std::to_string(cv::countNonZero(fit_mask)) +
                " pixels of the board are in view");

  Model model;
  model.pattern = &pattern;
  model.pose0 = world_to_camera0;
  model.centre = world_to_camera0 * board_center_world(board);
  model.subsamples = std::max(1, o.subsamples);
  model.params = o.fit_markers ? kParams : kParams - 1;
  model.max_blur = 2.0 * m / 3.5;  // 3.5 σ within the two margins rendered round the fit
  model.box_w = box.width;
  model.box_h = box.height;
  // Rendered: the fitted pixels and the blur's support around them.
  cv::Mat render_mask;
  cv::dilate(fit_mask, render_mask,
             cv::getStructuringElement(cv::MORPH_RECT, {4 * m + 1, 4 * m + 1}));
  for (int v = box.y; v < box.y + box.height; ++v)
    for (int u = box.x; u < box.x + box.width; ++u)
      if (render_mask.at<uint8_t>(v, u))
        model.render_pixels.push_back((v - box.y) * box.width + (u - box.x));
  // Each rendered pixel's sub-sample rays, S × S of them.
  auto set_rays = [&](Model& md, int S) {
    md.subsamples = S;
    md.rays.clear();
    md.rays.reserve(md.render_pixels.size() * S * S);
    for (const int i : md.render_pixels) {
      const int u = box.x + i % box.width, v = box.y + i / box.width;
      for (int sv = 0; sv < S; ++sv)
        for (int su = 0; su < S; ++su)
          md.rays.push_back(
              unproject(K, u + (su + 0.5) / S - 0.5, v + (sv + 0.5) / S - 0.5).cast<float>());
    }
  };
  set_rays(model, model.subsamples);
  const double cu = box.x + 0.5 * box.width, cv_ = box.y + 0.5 * box.height;
  const double su = 0.5 * box.width, sv = 0.5 * box.height;
  std::vector<Eigen::Matrix<double, 1, kShadingTerms>> rows;
  std::vector<int> cluster;
  for (int v = box.y; v < box.y + box.height; ++v)
    for (int u = box.x; u < box.x + box.width; ++u) {
      if (!fit_mask.at<uint8_t>(v, u)) continue;
      const float g = image.at(u, v);
      if (!(g > 0)) continue;  // no measurement
      if (!image.saturated.empty() && image.saturated[static_cast<size_t>(v) * image.width + u])
        continue;
      model.fit_pixels.push_back((v - box.y) * box.width + (u - box.x));
      model.observed.push_back(g);
      const double x = (u - cu) / su, y = (v - cv_) / sv;
      rows.push_back({1, x, y, x * x, x * y, y * y});
      cluster.push_back(square_of.at<uint16_t>(v, u));
    }
  model.shading.resize(static_cast<Eigen::Index>(rows.size()), kShadingTerms);
  for (size_t k = 0; k < rows.size(); ++k)
    model.shading.row(static_cast<Eigen::Index>(k)) = rows[k];

  double x[kParams] = {0, 0, 0, 0, 0, 0, o.initial_blur_sigma_px, 0};
  solve(model, x, o.max_iterations);

  BoardAlignment out;
  out.world_to_camera = model.pose(x);
  out.blur_sigma_px = std::clamp(x[6], 0.1, model.max_blur);
  out.marker_scale = 1 + x[7] * 1e-3;
  out.pixels = static_cast<int>(model.fit_pixels.size());
  std::vector<double> r(model.fit_pixels.size());
  Eigen::VectorXd levels;
  model.residuals(x, r.data(), &levels);
  double ss = 0;
  for (double e : r) ss += e * e;
  out.rms = std::sqrt(ss / std::max<size_t>(1, r.size()));
  out.contrast = levels[kShadingTerms];

  // Uncertainty: the cluster-robust (sandwich) covariance, the board's
  // squares as clusters. Residuals within a square are correlated (its
  // edges, the model's misfit there), so the fit's own curvature alone
  // would claim far too much; the spread of the squares' pulls does not.
  if (o.uncertainty) {
    const int P = model.params;
    std::vector<double> jac(r.size() * P);
    std::vector<double> rr(r.size());
    double* jp = jac.data();
    const double* xp = x;
    AlignmentCost(model).Evaluate(&xp, rr.data(), &jp);
    const Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>
        J(jac.data(), static_cast<Eigen::Index>(r.size()), P);
    std::map<int, Eigen::VectorXd> pulls;
    for (size_t k = 0; k < rr.size(); ++k) {
      auto [it, fresh] = pulls.try_emplace(cluster[k], Eigen::VectorXd::Zero(P));
      it->second += J.row(static_cast<Eigen::Index>(k)).transpose() * rr[k];
    }
    const int G = static_cast<int>(pulls.size());
    if (G > P) {
      // The squares' pulls, with the degrees of freedom the fit took from
      // them given back (G / (G − P), as HC1 does for single residuals).
      Eigen::MatrixXd meat = Eigen::MatrixXd::Zero(P, P);
      for (const auto& [c, g] : pulls) meat += g * g.transpose();
      meat *= static_cast<double>(G) / (G - P);
      const Eigen::MatrixXd bread = (J.transpose() * J).inverse();
      const Eigen::MatrixXd cov = bread * meat * bread;  // parameters' units: mrad, mm
      out.pose_covariance = cov.topLeftCorner<6, 6>();
      out.clusters = G;
      // 95 % bounds on the rotation's angle and the centre's displacement:
      // the 3-D error vector's χ² quantile along its widest axis.
      constexpr double kChi2_3dof_95 = 7.815;
      const Eigen::Matrix3d cov_rot = cov.topLeftCorner<3, 3>() * 1e-6;  // rad²
      Eigen::Matrix<double, 3, 6> dC;  // camera centre against the pose's correction
      const Eigen::Vector3d c0 = out.world_to_camera.inverse().translation();
      for (int j = 0; j < 6; ++j) {
        double xj[kParams];
        std::copy(x, x + kParams, xj);
        xj[j] += 1e-3;
        dC.col(j) = (model.pose(xj).inverse().translation() - c0) / 1e-3;
      }
      const Eigen::Matrix3d cov_centre = dC * cov.topLeftCorner<6, 6>() * dC.transpose();
      auto widest = [](const Eigen::Matrix3d& m) {
        return std::max(0.0, Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(m).eigenvalues()[2]);
      };
      out.rotation_bound_rad = std::sqrt(kChi2_3dof_95 * widest(cov_rot));
      out.centre_bound_m = std::sqrt(kChi2_3dof_95 * widest(cov_centre));
    }
    // The model's own discretisation errs alike on every square, which the
    // squares' spread cannot see: refit with a coarser pixel integral and
    // add the pose's move (an error larger than the finer model's own).
    if (o.discretisation_check && model.subsamples > 2) {
      Model coarse = model;
      set_rays(coarse, model.subsamples - 2);
      double xc[kParams];
      std::copy(x, x + kParams, xc);
      solve(coarse, xc, o.max_iterations);
      const Eigen::Isometry3d Tc = coarse.pose(xc);
      const double drot = rotation_angle(Tc.linear(), out.world_to_camera.linear());
      const double dcentre =
          (Tc.inverse().translation() - out.world_to_camera.inverse().translation()).norm();
      out.rotation_bound_rad = std::hypot(out.rotation_bound_rad, drot);
      out.centre_bound_m = std::hypot(out.centre_bound_m, dcentre);
    }
  }
  return out;
}

}  // namespace breathcam
