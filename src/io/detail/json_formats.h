#pragma once
// Internal to io: JSON conversion of the objects embedded in several files.
#include "io/detail/json_util.h"
#include "io/types.h"

namespace breathcam::detail {

Board board_from_json(const json& j, const std::string& file, const std::string& prefix = "");
json board_to_json(const Board& board);
Intrinsics intrinsics_from_json(const json& j, const std::string& file,
                                const std::string& prefix = "");
json intrinsics_to_json(const Intrinsics& intrinsics);
CameraParameters camera_from_json(const json& j, const std::string& file,
                                  const std::string& prefix = "");
json camera_to_json(const CameraParameters& camera);

}  // namespace breathcam::detail
