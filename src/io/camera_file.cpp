#include "io/camera_file.h"

#include <cmath>

#include "io/detail/json_formats.h"

namespace breathcam {
namespace detail {

Intrinsics intrinsics_from_json(const json& j, const std::string& file, const std::string& prefix) {
  Intrinsics in;
  in.width = get_int(j, "width", file, prefix);
  in.height = get_int(j, "height", file, prefix);
  if (in.width <= 0 || in.height <= 0)
    fail(file, "fields '" + prefix + "width/height' must be positive, got " +
                   std::to_string(in.width) + "×" + std::to_string(in.height));
  const auto k = get_numbers(j, "intrinsic_matrix", file, 9, prefix);
  // Column-major 3×3: [fx 0 0 | 0 fy 0 | cx cy 1].
  if (k[1] != 0 || k[2] != 0 || k[5] != 0 || k[8] != 1)
    fail(file, "field '" + prefix +
                   "intrinsic_matrix' must be column-major [fx,0,0,0,fy,0,cx,cy,1] (skew is not "
                   "supported)");
  in.fx = k[0];
  in.fy = k[4];
  in.cx = k[6];
  in.cy = k[7];
  if (!(in.fx > 0 && in.fy > 0))
    fail(file, "field '" + prefix + "intrinsic_matrix' has non-positive focal length");
  if (j.contains("distortion") && !j["distortion"].is_null()) {
    const auto d = get_numbers(j, "distortion", file, -1, prefix);
    const size_t n = d.size();
    if (n != 4 && n != 5 && n != 8 && n != 12 && n != 14)
      fail(file, "field '" + prefix + "distortion' has " + std::to_string(n) +
                     " coefficients; OpenCV's forms have 4, 5, 8, 12 or 14 (k1, k2, p1, p2[, "
                     "k3[, k4, k5, k6[, s1…s4[, τx, τy]]]])");
    if (n == 14 && (d[12] != 0 || d[13] != 0))
      fail(file, "field '" + prefix +
                     "distortion' has a tilted sensor (τx, τy non-zero), which is not supported");
    in.distortion = d;
  }
  return in;
}

json intrinsics_to_json(const Intrinsics& in) {
  json j{{"width", in.width},
         {"height", in.height},
         {"intrinsic_matrix", {in.fx, 0.0, 0.0, 0.0, in.fy, 0.0, in.cx, in.cy, 1.0}}};
  if (in.distortion) j["distortion"] = *in.distortion;
  return j;
}

CameraParameters camera_from_json(const json& j, const std::string& file,
                                  const std::string& prefix) {
  const std::string cls = get_string(j, "class_name", file, prefix);
  if (cls != "PinholeCameraParameters")
    fail(file, "field '" + prefix + "class_name' is \"" + cls +
                   "\", expected \"PinholeCameraParameters\"");
  CameraParameters cam;
  const auto e = get_numbers(j, "extrinsic", file, 16, prefix);
  Eigen::Matrix4d m;
  for (int c = 0; c < 4; ++c)
    for (int r = 0; r < 4; ++r) m(r, c) = e[c * 4 + r];  // column-major
  const Eigen::Matrix3d R = m.topLeftCorner<3, 3>();
  const double ortho = (R.transpose() * R - Eigen::Matrix3d::Identity()).norm();
  if (ortho > 1e-6 || std::abs(R.determinant() - 1.0) > 1e-6)
    fail(file,
         "field '" + prefix + "extrinsic' is not a rigid transform (rotation not orthonormal)");
  if (m.row(3).cwiseAbs().sum() - std::abs(m(3, 3)) > 1e-12 || std::abs(m(3, 3) - 1) > 1e-12)
    fail(file, "field '" + prefix + "extrinsic' must have last row 0 0 0 1");
  cam.world_to_camera.matrix() = m;
  cam.intrinsics =
      intrinsics_from_json(get_object(j, "intrinsic", file, prefix), file, prefix + "intrinsic.");
  return cam;
}

json camera_to_json(const CameraParameters& cam) {
  const Eigen::Matrix4d& m = cam.world_to_camera.matrix();
  std::vector<double> e(16);
  for (int c = 0; c < 4; ++c)
    for (int r = 0; r < 4; ++r) e[c * 4 + r] = m(r, c);
  return json{{"class_name", "PinholeCameraParameters"},
              {"version_major", 1},
              {"version_minor", 0},
              {"extrinsic", e},
              {"intrinsic", intrinsics_to_json(cam.intrinsics)}};
}

}  // namespace detail

Intrinsics read_intrinsics(const std::string& path) {
  return detail::intrinsics_from_json(detail::read_json_file(path), path);
}

void write_intrinsics(const std::string& path, const Intrinsics& intrinsics) {
  detail::write_json_file(path, detail::intrinsics_to_json(intrinsics));
}

Rig read_rig(const std::string& path) {
  const auto j = detail::read_json_file(path);
  detail::check_format(j, "breathcam-rig", 1, path);
  Rig rig;
  rig.board = detail::board_from_json(detail::get_object(j, "board", path), path, "board.");
  const auto& cams = detail::get_object(j, "cameras", path);
  if (cams.empty()) fail(path, "field 'cameras' is empty");
  for (const auto& [name, entry] : cams.items()) {
    rig.cameras[name] = detail::camera_from_json(entry, path, "cameras." + name + ".");
  }
  if (j.contains("residual_mm")) {
    const auto& res = detail::get_object(j, "residual_mm", path);
    for (const auto& [name, value] : res.items()) {
      if (!value.is_number()) fail(path, "field 'residual_mm." + name + "' must be a number");
      rig.residual_mm[name] = value.get<double>();
    }
  }
  return rig;
}

void write_rig(const std::string& path, const Rig& rig) {
  detail::json cams = detail::json::object();
  for (const auto& [name, cam] : rig.cameras) cams[name] = detail::camera_to_json(cam);
  detail::json res = detail::json::object();
  for (const auto& [name, r] : rig.residual_mm) res[name] = r;
  detail::write_json_file(path, detail::json{{"format", "breathcam-rig"},
                                             {"version", 1},
                                             {"board", detail::board_to_json(rig.board)},
                                             {"cameras", cams},
                                             {"residual_mm", res}});
}

void write_camera_parameters(const std::string& path, const CameraParameters& camera) {
  detail::write_json_file(path, detail::camera_to_json(camera));
}

}  // namespace breathcam
