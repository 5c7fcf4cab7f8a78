#include "calib/calibrate.h"

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <map>
#include <sstream>

#include <opencv2/calib3d.hpp>

#include "calib/board_geometry.h"
#include "calib/charuco.h"
#include "calib/charuco_detect.h"
#include "calib/rigid_fit.h"
#include "io/error.h"
#include "io/pinhole.h"

namespace breathcam {

namespace {

constexpr double kPi = 3.14159265358979323846;

// World → board frame (spec §1): (x, y, z)_board = (x, −y, −z)_world.
Eigen::Isometry3d world_to_board() {
  Eigen::Isometry3d F = Eigen::Isometry3d::Identity();
  F.linear() = Eigen::Vector3d(1, -1, -1).asDiagonal();
  return F;
}

// What one camera's frames add up to.
struct Accumulator {
  int frames = 0, frames_with_image = 0, frames_used = 0, markers_max = 0, rejected = 0;
  std::map<int, std::pair<Eigen::Vector2d, int>> corners;  // id → (sum, count)
  DepthAverager depth;
  std::vector<double> image_sum;   // IR (or grey) summed over the frames with an image
  std::vector<uint8_t> saturated;  // some frame reached the top code there
  int image_width = 0, image_height = 0;

  void add_image(const GreyImage& g) {
    if (image_sum.empty()) {
      image_width = g.width;
      image_height = g.height;
      image_sum.assign(g.values.size(), 0.0);
      saturated.assign(g.values.size(), 0);
    }
    if (g.width != image_width || g.height != image_height) return;  // counted, not averaged
    const uint16_t top = static_cast<uint16_t>((1u << std::clamp(g.bits, 1, 16)) - 1);
    for (size_t i = 0; i < g.values.size(); ++i) {
      image_sum[i] += g.values[i];
      if (g.values[i] >= top) saturated[i] = 1;
    }
  }
  MeanImage mean_image() const {
    MeanImage m;
    m.width = image_width;
    m.height = image_height;
    m.values.resize(image_sum.size());
    for (size_t i = 0; i < image_sum.size(); ++i)
      m.values[i] = static_cast<float>(image_sum[i] / std::max(1, frames_with_image));
    m.saturated = saturated;
    return m;
  }
};

GreyImage grey_of(const Frame& f) {
  if (f.ir) return *f.ir;
  const ColorImage& c = *f.color;
  GreyImage g;
  g.width = c.width;
  g.height = c.height;
  g.bits = 8;
  g.values.resize(static_cast<size_t>(c.width) * c.height);
  for (size_t i = 0; i < g.values.size(); ++i)
    g.values[i] = static_cast<uint16_t>(0.299 * c.rgb[3 * i] + 0.587 * c.rgb[3 * i + 1] +
                                        0.114 * c.rgb[3 * i + 2] + 0.5);
  return g;
}

struct Plane {
  Eigen::Vector3d n =
      Eigen::Vector3d::UnitZ();  // unit normal, pointing to the camera's side… or away
  double d = 0;                  // n·X = d
  double rms_m = 0;
  int points = 0;
};

// Least-squares plane through points, twice re-fitted without > 3σ outliers.
Plane fit_plane(const std::vector<Eigen::Vector3d>& pts) {
  std::vector<char> use(pts.size(), 1);
  Plane p;
  for (int iter = 0; iter < 3; ++iter) {
    Eigen::Vector3d c = Eigen::Vector3d::Zero();
    int n = 0;
    for (size_t i = 0; i < pts.size(); ++i)
      if (use[i]) {
        c += pts[i];
        ++n;
      }
    if (n < 3) break;
    c /= n;
    Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
    for (size_t i = 0; i < pts.size(); ++i)
      if (use[i]) cov += (pts[i] - c) * (pts[i] - c).transpose();
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(cov);
    p.n = es.eigenvectors().col(0);
    p.d = p.n.dot(c);
    double s2 = 0;
    for (size_t i = 0; i < pts.size(); ++i)
      if (use[i]) s2 += std::pow(p.n.dot(pts[i]) - p.d, 2);
    p.rms_m = std::sqrt(s2 / n);
    p.points = n;
    for (size_t i = 0; i < pts.size(); ++i) use[i] = std::abs(p.n.dot(pts[i]) - p.d) < 3 * p.rms_m;
  }
  return p;
}

bool inside(const std::vector<Eigen::Vector2d>& poly, double u, double v) {
  bool in = false;
  for (size_t i = 0, j = poly.size() - 1; i < poly.size(); j = i++) {
    if ((poly[i].y() > v) != (poly[j].y() > v) &&
        u < (poly[j].x() - poly[i].x()) * (v - poly[i].y()) / (poly[j].y() - poly[i].y()) +
                poly[i].x())
      in = !in;
  }
  return in;
}

// Depth at a sub-pixel position, metres, from the valid neighbours (0 if too few).
double bilinear_depth(const MeanDepth& d, double u, double v) {
  const int u0 = static_cast<int>(std::floor(u)), v0 = static_cast<int>(std::floor(v));
  if (u0 < 0 || v0 < 0 || u0 + 1 >= d.width || v0 + 1 >= d.height) return 0;
  double sum = 0, wsum = 0;
  for (int dv = 0; dv <= 1; ++dv)
    for (int du = 0; du <= 1; ++du) {
      const float z = d.at(u0 + du, v0 + dv);
      if (z == 0) continue;
      const double w = (du ? u - u0 : 1 - (u - u0)) * (dv ? v - v0 : 1 - (v - v0));
      sum += w * z;
      wsum += w;
    }
  return wsum > 0.5 ? sum / wsum : 0;
}

CameraCalibration calibrate_camera(const CameraInfo& info, const Accumulator& acc,
                                   const MeanDepth& depth, const Board& board,
                                   const CalibrationOptions& o) {
  const std::string& cam = info.name;
  const Intrinsics& K = info.intrinsics;
  if (acc.frames_with_image == 0)
    throw Error(cam + ": no IR or colour images in " + std::to_string(acc.frames) +
                " frames; calibration finds the board in them (ir.txt or color.txt)");
  if (acc.frames_used == 0)
    throw Error(cam + ": board not found in any of " + std::to_string(acc.frames_with_image) +
                " frames (at most " + std::to_string(acc.markers_max) + " " + board.dictionary +
                " markers decoded in one frame); is the board in view, and does the board file "
                "match the print?");
  if (static_cast<int>(acc.corners.size()) < o.min_corners)
    throw Error(cam + ": only " + std::to_string(acc.corners.size()) + " board corners found in " +
                std::to_string(acc.frames_used) + " frames, fewer than the " +
                std::to_string(o.min_corners) +
                " a reliable pose needs; make more of the board visible to this camera");

  // Corner positions averaged over frames (the board does not move).
  std::vector<int> ids;
  std::vector<Eigen::Vector2d> px;
  for (const auto& [id, sc] : acc.corners) {
    ids.push_back(id);
    px.push_back(sc.first / sc.second);
  }
  const auto corners_world_all = board_corners_world(board);
  std::vector<Eigen::Vector3d> corners_world;
  for (int id : ids) corners_world.push_back(corners_world_all[id]);

  // Image-only pose: PnP (IPPE, refined by Levenberg–Marquardt).
  const auto cvboard = make_charuco_board(board);
  std::vector<cv::Point3f> obj;
  std::vector<cv::Point2f> img;
  for (size_t k = 0; k < ids.size(); ++k) {
    obj.push_back(cvboard->chessboardCorners[ids[k]]);
    img.emplace_back(static_cast<float>(px[k].x()), static_cast<float>(px[k].y()));
  }
  const cv::Mat Kcv = (cv::Mat_<double>(3, 3) << K.fx, 0, K.cx, 0, K.fy, K.cy, 0, 0, 1);
  cv::Mat dist =
      cv::Mat::zeros(1, K.distortion ? static_cast<int>(K.distortion->size()) : 5, CV_64F);
  if (K.distortion)
    for (size_t i = 0; i < K.distortion->size(); ++i)
      dist.at<double>(static_cast<int>(i)) = (*K.distortion)[i];
  cv::Mat rvec, tvec;
  if (!cv::solvePnP(obj, img, Kcv, dist, rvec, tvec, false, cv::SOLVEPNP_IPPE))
    throw Error(cam + ": cannot estimate the board pose from " + std::to_string(ids.size()) +
                " corners");
  cv::solvePnPRefineLM(obj, img, Kcv, dist, rvec, tvec);
  cv::Mat Rcv;
  cv::Rodrigues(rvec, Rcv);
  Eigen::Isometry3d board_to_cam = Eigen::Isometry3d::Identity();
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) board_to_cam.linear()(r, c) = Rcv.at<double>(r, c);
    board_to_cam.translation()[r] = tvec.at<double>(r);
  }
  const Eigen::Isometry3d pnp_pose = board_to_cam * world_to_board();
  // The image pose: PnP on the corners, or the whole pattern fitted from there.
  // Image-only methods take it as the camera's pose; depth only checks it.
  const bool image_only =
      o.method == CalibrationMethod::Pnp || o.method == CalibrationMethod::Pattern;
  Eigen::Isometry3d image_pose = pnp_pose;
  BoardAlignment alignment;
  if (o.method == CalibrationMethod::Pattern) {
    const MeanImage image = acc.mean_image();
    if (image.width != K.width || image.height != K.height)
      throw Error(cam + ": IR image is " + std::to_string(image.width) + "×" +
                  std::to_string(image.height) + " but the camera's intrinsics are " +
                  std::to_string(K.width) + "×" + std::to_string(K.height) +
                  "; the pattern fit needs the image the intrinsics describe (or --method "
                  "combined)");
    try {
      alignment = align_board(image, K, board, pnp_pose, o.alignment);
    } catch (const Error& e) {
      throw Error(cam + ": " + e.what());
    }
    image_pose = alignment.world_to_camera;
  }

  // Board plane from depth: pixels inside the printed squares (inset), averaged over frames.
  const double W = board.squares_x * board.square_length_m,
               Hb = board.squares_y * board.square_length_m;
  const double in = o.plane_inset_m;
  std::vector<Eigen::Vector2d> poly;
  for (const Eigen::Vector3d& c :
       {Eigen::Vector3d(in, -in, 0), Eigen::Vector3d(W - in, -in, 0),
        Eigen::Vector3d(W - in, -(Hb - in), 0), Eigen::Vector3d(in, -(Hb - in), 0)})
    poly.push_back(project(K, image_pose * c));
  std::vector<Eigen::Vector3d> plane_pts;
  double umin = 1e9, umax = -1e9, vmin = 1e9, vmax = -1e9;
  for (const auto& p : poly) {
    umin = std::min(umin, p.x());
    umax = std::max(umax, p.x());
    vmin = std::min(vmin, p.y());
    vmax = std::max(vmax, p.y());
  }
  for (int v = std::max(0, static_cast<int>(vmin));
       v <= std::min(K.height - 1, static_cast<int>(vmax) + 1); ++v)
    for (int u = std::max(0, static_cast<int>(umin));
         u <= std::min(K.width - 1, static_cast<int>(umax) + 1); ++u) {
      const float z = depth.width == K.width ? depth.at(u, v) : 0.0f;
      if (z == 0 || !inside(poly, u, v)) continue;
      plane_pts.push_back(unproject(K, u, v) * static_cast<double>(z));
    }
  const bool need_depth = o.method != CalibrationMethod::Pnp;
  if (need_depth && plane_pts.size() < 100)
    throw Error(
        cam + ": no depth on the board (" + std::to_string(plane_pts.size()) +
        " valid depth pixels inside it); calibration needs depth frames that see the board");
  Plane plane;
  if (plane_pts.size() >= 100) plane = fit_plane(plane_pts);

  // 3D corners measured by this camera.
  double scale_check = 0;  // similarity scale before the distance is fixed (combined)
  double depth_offset_mm = 0;
  double size_weight = 0;
  std::vector<Eigen::Vector3d> measured;
  std::vector<Eigen::Vector3d> model;
  if (o.method == CalibrationMethod::Depth) {
    for (size_t k = 0; k < ids.size(); ++k) {
      const double z = bilinear_depth(depth, px[k].x(), px[k].y());
      if (z <= 0) continue;
      measured.push_back(unproject(K, px[k].x(), px[k].y()) * z);
      model.push_back(corners_world[k]);
    }
  } else {
    // Rays through the image corners meet the board plane: from depth
    // (combined) or from the image pose (pnp, pattern).
    Eigen::Vector3d n = plane.n;
    double d = plane.d;
    if (image_only) {
      n = image_pose.linear() * Eigen::Vector3d::UnitZ();
      d = n.dot(image_pose.translation());
    }
    for (size_t k = 0; k < ids.size(); ++k) {
      const Eigen::Vector3d r = unproject(K, px[k].x(), px[k].y());
      measured.push_back(r * (d / n.dot(r)));
      model.push_back(corners_world[k]);
    }
    if (o.method == CalibrationMethod::Combined) {
      // Time-of-flight depth carries offsets common to the whole image
      // (temperature, modulation): they move the plane, not its tilt. The
      // board's known size measures the distance too: corners on a plane too
      // far by δ spread by (d + δ)/d, which the similarity scale s measures.
      // The two distances are mixed by their uncertainties: the sensor's
      // offset for depth, the scale fit's own scatter for the board's size.
      const RigidFit sim = fit_rigid(model, measured);
      scale_check = sim.scale;
      Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
      for (const auto& x : measured) centroid += x / static_cast<double>(measured.size());
      double spread2 = 0;
      for (const auto& x : measured) spread2 += (x - centroid).squaredNorm() / measured.size();
      const double sigma_scale = sim.rms_m / std::sqrt(spread2 * measured.size());
      const double d_size = d / sim.scale;
      const double var_size = std::pow(std::abs(d_size) * sigma_scale, 2);
      const double var_depth = std::pow(o.depth_offset_sigma_mm / 1000, 2);
      const double d_mix = (d * var_size + d_size * var_depth) / (var_size + var_depth);
      for (auto& x : measured) x *= d_mix / d;
      depth_offset_mm = (d - d_size) * 1000;
      size_weight = var_depth / (var_size + var_depth);
    }
  }
  if (measured.size() < static_cast<size_t>(o.min_corners))
    throw Error(cam + ": only " + std::to_string(measured.size()) +
                " board corners have depth under them");
  const RigidFit fit = fit_rigid(model, measured);
  // The board must measure its own size: by depth (combined, depth) or by PnP's plane against
  // depth.
  if (scale_check == 0) scale_check = fit.scale;
  if (image_only && plane.points > 0) {
    const Eigen::Vector3d n = image_pose.linear() * Eigen::Vector3d::UnitZ();
    const double d_image = std::abs(n.dot(image_pose.translation()));
    scale_check = std::abs(plane.d) / d_image;
    depth_offset_mm = (std::abs(plane.d) - d_image) * 1000;
  }
  if (std::abs(scale_check - 1) > o.max_scale_error) {
    std::ostringstream msg;
    msg.precision(4);
    msg << cam << ": depth and image disagree on the board's size by "
        << (scale_check > 1 ? "+" : "") << (scale_check - 1) * 100
        << " % (board file: square_length_m " << board.square_length_m
        << "; the print measures about " << board.square_length_m * scale_check
        << "); does the board file match the printed board?";
    throw Error(msg.str());
  }

  CameraCalibration out;
  out.name = cam;
  out.parameters.intrinsics = K;
  out.parameters.world_to_camera = image_only ? image_pose : fit.transform;
  // Spec §4: RMS distance between the measured corners and the board's known corners, after the
  // fit.
  double sum = 0;
  for (size_t k = 0; k < model.size(); ++k)
    sum += (out.parameters.world_to_camera * model[k] - measured[k]).squaredNorm();
  out.residual_mm = std::sqrt(sum / model.size()) * 1000;
  out.plane_rms_mm = plane.rms_m * 1000;
  out.depth_offset_mm = depth_offset_mm;
  out.size_weight = size_weight;
  out.frames_total = acc.frames;
  out.frames_used = acc.frames_used;
  out.markers_max = acc.markers_max;
  out.corners = static_cast<int>(ids.size());
  out.corners_rejected = acc.rejected;
  const Eigen::Isometry3d cam_to_world = out.parameters.world_to_camera.inverse();
  const Eigen::Vector3d centre = cam_to_world.translation();
  const Eigen::Vector3d axis = cam_to_world.linear().col(2);
  out.height_m = centre.z();
  out.distance_m = (centre - board_center_world(board)).norm();
  out.view_angle_deg = std::asin(std::clamp(-axis.z(), -1.0, 1.0)) * 180 / kPi;
  if (o.method == CalibrationMethod::Pattern) {
    out.pattern_rms = alignment.rms;
    out.pattern_contrast = alignment.contrast;
    out.blur_px = alignment.blur_sigma_px;
    out.pattern_pixels = alignment.pixels;
    out.rotation_bound_deg = alignment.rotation_bound_rad * 180 / kPi;
    out.centre_bound_mm = alignment.centre_bound_m * 1000;
  }
  return out;
}

}  // namespace

CalibrationMethod parse_calibration_method(const std::string& name) {
  if (name == "pattern") return CalibrationMethod::Pattern;
  if (name == "combined") return CalibrationMethod::Combined;
  if (name == "depth") return CalibrationMethod::Depth;
  if (name == "pnp") return CalibrationMethod::Pnp;
  throw Error("calibration method \"" + name + "\": choose pattern, combined, depth or pnp");
}

const char* to_string(CalibrationMethod m) {
  return m == CalibrationMethod::Pattern    ? "pattern"
         : m == CalibrationMethod::Combined ? "combined"
         : m == CalibrationMethod::Depth    ? "depth"
                                            : "pnp";
}

CalibrationResult calibrate(FrameSource& source, const Board& board, const CalibrationOptions& o,
                            const std::function<void(int64_t, int64_t)>& progress) {
  make_charuco_board(board);  // fails early on a board OpenCV cannot make
  const auto& cams = source.cameras();
  std::vector<Accumulator> acc(cams.size());
  int64_t read = 0;
  const int64_t total = source.size_hint();
  while (auto f = source.next()) {
    ++read;
    Accumulator& a = acc.at(f->camera);
    if (o.max_frames > 0 && a.frames >= o.max_frames) continue;
    ++a.frames;
    a.depth.add(f->depth);
    if (f->ir || f->color) {
      ++a.frames_with_image;
      const GreyImage grey = grey_of(*f);
      if (o.method == CalibrationMethod::Pattern) a.add_image(grey);
      const CharucoDetection d = detect_charuco(grey, board);
      a.markers_max = std::max(a.markers_max, d.markers);
      a.rejected += d.rejected;
      if (d.corners.size() >= 4) {
        ++a.frames_used;
        for (size_t k = 0; k < d.ids.size(); ++k) {
          // Eigen vectors are not zeroed by value-initialisation: insert explicitly.
          auto [it, fresh] = a.corners.try_emplace(d.ids[k], Eigen::Vector2d::Zero(), 0);
          it->second.first += d.corners[k];
          ++it->second.second;
        }
      }
    }
    if (progress && (read % 10 == 0 || read == total)) progress(read, total);
  }
  CalibrationResult result;
  result.rig.board = board;
  for (size_t c = 0; c < cams.size(); ++c) result.mean_depth.push_back(acc[c].depth.mean());
  for (size_t c = 0; c < cams.size(); ++c) {
    CameraCalibration cc = calibrate_camera(cams[c], acc[c], result.mean_depth[c], board, o);
    result.rig.cameras[cc.name] = cc.parameters;
    result.rig.residual_mm[cc.name] = cc.residual_mm;
    result.cameras.push_back(std::move(cc));
  }
  return result;
}

}  // namespace breathcam
