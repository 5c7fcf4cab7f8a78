#pragma once
/// Open3D camera JSON: intrinsic.json (spec §3) and rig.json (spec §4).
#include <string>

#include "io/types.h"

namespace breathcam {

Intrinsics read_intrinsics(const std::string& path);
void write_intrinsics(const std::string& path, const Intrinsics& intrinsics);

/// Reads rig.json; every camera entry must be a valid PinholeCameraParameters.
Rig read_rig(const std::string& path);
/// Writes rig.json atomically (a reader never sees half a file).
void write_rig(const std::string& path, const Rig& rig);
/// Writes one rig camera alone, as Open3D's WritePinholeCameraParameters would.
void write_camera_parameters(const std::string& path, const CameraParameters& camera);

}  // namespace breathcam
