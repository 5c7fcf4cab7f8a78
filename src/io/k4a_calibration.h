#pragma once
/// The factory calibration an Azure Kinect (or an Orbbec Femto through its
/// K4A wrapper) reports, as `calibration.json` (k4arecorder embeds it in the
/// MKV as an attachment; the SDK exports the same text), turned into the
/// depth camera's intrinsics for one depth mode.
#include <string>

#include "io/types.h"

namespace breathcam {

/// json_text: the calibration's JSON ("CalibrationInformation" → "Cameras",
/// the camera whose Location is CALIBRATION_CameraLocationD0). depth_mode:
/// the recording's K4A_DEPTH_MODE tag: NFOV_UNBINNED (640 × 576),
/// NFOV_2X2BINNED (320 × 288), WFOV_UNBINNED or PASSIVE_IR (1024 × 1024),
/// WFOV_2X2BINNED (512 × 512). `source` names the file in errors.
///
/// The calibration is stored unitised for the 1024 × 1024 sensor, its
/// origin at the corner of the top-left pixel; the mode's image is that
/// sensor binned and cropped. As the SDK does it
/// (transformation_get_mode_specific_camera_calibration): f = f_unit ×
/// binned size, c = c_unit × binned size − crop offset − 0.5 (pixel centres).
/// The lens model (Brown–Conrady, the SDK's rational k1–k6 with p1, p2)
/// becomes OpenCV's 8 coefficients k1, k2, p1, p2, k3, k4, k5, k6 (the file
/// lists p2 before p1).
Intrinsics k4a_depth_intrinsics(const std::string& json_text, const std::string& depth_mode,
                                const std::string& source);

/// The depth mode whose image is width × height ("NFOV_UNBINNED" for
/// 640 × 576, …; 1024 × 1024 is WFOV_UNBINNED); empty when none is.
std::string k4a_depth_mode_for(int width, int height);

/// The inverse of k4a_depth_intrinsics: a calibration.json holding the depth
/// camera only, whose conversion for the depth mode of the intrinsics' size
/// gives them back (to a few ulps: the numbers are written as doubles, where
/// a device stores floats). Distortion of 4, 5 or 8 coefficients (none:
/// zeros). Errors: no depth mode of that size, 12 or 14 coefficients.
std::string k4a_calibration_json(const Intrinsics& intrinsics);

}  // namespace breathcam
