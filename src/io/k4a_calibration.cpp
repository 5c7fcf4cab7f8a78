#include "io/k4a_calibration.h"

#include <array>

#include "io/detail/json_util.h"
#include "io/error.h"

namespace breathcam {

namespace {

struct DepthModeInfo {
  const char* name;
  int binned = 1024;           // the sensor's 1024 × 1024, binned to this size
  int crop_x = 0, crop_y = 0;  // offset of the mode's image in the binned one
  int width = 1024, height = 1024;
};

// The SDK's table (mode_specific_calibration.c).
constexpr std::array<DepthModeInfo, 5> kModes{{{"NFOV_2X2BINNED", 512, 96, 90, 320, 288},
                                               {"NFOV_UNBINNED", 1024, 192, 180, 640, 576},
                                               {"WFOV_2X2BINNED", 512, 0, 0, 512, 512},
                                               {"WFOV_UNBINNED", 1024, 0, 0, 1024, 1024},
                                               {"PASSIVE_IR", 1024, 0, 0, 1024, 1024}}};

}  // namespace

Intrinsics k4a_depth_intrinsics(const std::string& text, const std::string& depth_mode,
                                const std::string& source) {
  const DepthModeInfo* mode = nullptr;
  for (const auto& m : kModes)
    if (depth_mode == m.name) mode = &m;
  if (!mode)
    fail(source, "unknown Azure Kinect depth mode \"" + depth_mode +
                     "\" (expected NFOV_UNBINNED, NFOV_2X2BINNED, WFOV_UNBINNED, WFOV_2X2BINNED "
                     "or PASSIVE_IR)");
  detail::json j;
  try {
    j = detail::json::parse(text);
  } catch (const detail::json::exception& e) {  // parse_error, or a number out of range
    fail(source, std::string("the calibration is not valid JSON: ") + e.what());
  }
  const auto info = j.find("CalibrationInformation");
  if (info == j.end() || !info->is_object() || !info->contains("Cameras") ||
      !(*info)["Cameras"].is_array())
    fail(source, "the calibration has no \"CalibrationInformation\" → \"Cameras\" list");
  try {
    for (const auto& cam : (*info)["Cameras"]) {
      if (!cam.is_object() || cam.value("Location", "") != "CALIBRATION_CameraLocationD0") continue;
      const auto w = cam.value("SensorWidth", 0), h = cam.value("SensorHeight", 0);
      if (w != 1024 || h != 1024)
        fail(source, "the depth camera's calibration is for a " + std::to_string(w) + "×" +
                         std::to_string(h) + " sensor, expected 1024×1024");
      const auto in = cam.find("Intrinsics");
      if (in == cam.end() || !in->is_object())
        fail(source, "the depth camera's calibration has no \"Intrinsics\"");
      const std::string model = in->value("ModelType", "");
      if (model != "CALIBRATION_LensDistortionModelBrownConrady" &&
          model != "CALIBRATION_LensDistortionModelRational6KT")
        fail(source, "the depth camera's lens model \"" + model +
                         "\" is not supported (Brown–Conrady or Rational6KT)");
      const auto p = in->find("ModelParameters");
      if (p == in->end() || !p->is_array() || p->size() < 14)
        fail(source, "the depth camera's \"ModelParameters\" must hold 14 numbers");
      std::array<double, 14> v{};
      for (size_t i = 0; i < 14; ++i) {
        if (!(*p)[i].is_number())
          fail(source,
               "the depth camera's \"ModelParameters\"[" + std::to_string(i) + "] is not a number");
        v[i] = (*p)[i].get<double>();
      }
      // cx, cy, fx, fy, k1…k6, codx, cody, p2, p1 (codx, cody: Rational6KT's
      // centre of distortion, 0 for Brown–Conrady).
      if (v[10] != 0 || v[11] != 0)
        fail(source,
             "the depth camera's centre of distortion (codx, cody) is not zero, which "
             "OpenCV's model cannot express");
      Intrinsics K;
      K.width = mode->width;
      K.height = mode->height;
      K.fx = v[2] * mode->binned;
      K.fy = v[3] * mode->binned;
      K.cx = v[0] * mode->binned - mode->crop_x - 0.5;
      K.cy = v[1] * mode->binned - mode->crop_y - 0.5;
      if (!(K.fx > 0 && K.fy > 0)) fail(source, "the depth camera's focal length is not positive");
      K.distortion = std::vector<double>{v[4], v[5], v[13], v[12], v[6], v[7], v[8], v[9]};
      return K;
    }
  } catch (const detail::json::exception& e) {
    fail(source, std::string("the calibration's depth camera is malformed: ") + e.what());
  }
  fail(source, "the calibration has no depth camera (Location CALIBRATION_CameraLocationD0)");
}

std::string k4a_depth_mode_for(int width, int height) {
  for (const auto& m : kModes)
    if (m.width == width && m.height == height) return m.name;
  return "";
}

std::string k4a_calibration_json(const Intrinsics& K) {
  const std::string mode_name = k4a_depth_mode_for(K.width, K.height);
  if (mode_name.empty())
    throw Error("Azure Kinect calibration: no depth mode has a " + std::to_string(K.width) + "×" +
                std::to_string(K.height) + " image");
  const DepthModeInfo* mode = nullptr;
  for (const auto& m : kModes)
    if (mode_name == m.name) mode = &m;
  std::vector<double> d(8, 0.0);
  if (K.distortion) {
    if (K.distortion->size() > 8)
      throw Error("Azure Kinect calibration: " + std::to_string(K.distortion->size()) +
                  " distortion coefficients; the device's model holds 8 (k1–k6, p1, p2)");
    std::copy(K.distortion->begin(), K.distortion->end(), d.begin());
  }
  const double b = mode->binned;
  detail::json params = detail::json::array();
  for (double v : {(K.cx + 0.5 + mode->crop_x) / b, (K.cy + 0.5 + mode->crop_y) / b, K.fx / b,
                   K.fy / b, d[0], d[1], d[4], d[5], d[6], d[7], 0.0, 0.0, d[3], d[2]})
    params.push_back(v);
  detail::json cam = {{"Location", "CALIBRATION_CameraLocationD0"},
                      {"Purpose", "CALIBRATION_CameraPurposeDepth"},
                      {"SensorWidth", 1024},
                      {"SensorHeight", 1024},
                      {"MetricRadius", 1.74},
                      {"Intrinsics",
                       {{"ModelType", "CALIBRATION_LensDistortionModelBrownConrady"},
                        {"ModelParameterCount", 14},
                        {"ModelParameters", params}}}};
  detail::json j = {{"CalibrationInformation", {{"Cameras", detail::json::array({cam})}}}};
  return j.dump(2);
}

}  // namespace breathcam
