#pragma once
// validate's regional breathing table (issue 17, docs/regions.md): per session
// the thorax's and the left side's share of Vt, the thoraco-abdominal phase
// angle and the abdomen's lag behind the whole breath, measured against the
// same figures of the session's true regional curves where it has them (the
// simulator's truth/volume.csv), analysed the same way.
#include <optional>
#include <string>
#include <vector>

#include "breath/regional_breaths.h"

namespace breathcam::app {

struct RegionsRow {
  std::string name;
  std::optional<RegionalSummary> measured;  ///< none: no regions (poisson, --no-regions, failed)
  std::optional<RegionalSummary> truth;     ///< none: no true regional curves
};

/// The regional figures of a curve file that has thorax_ml and abdomen_ml
/// columns (left_ml and right_ml used when both are there): its breaths
/// found on its volume_ml as `analyse` finds them. None when the file does
/// not exist or lacks those columns; throws Error on a malformed file.
std::optional<RegionalSummary> regional_figures_of_csv(const std::string& path);

/// Prints the table (title line first), or nothing when no row was measured.
void print_regions_table(const std::string& title, const std::vector<RegionsRow>& rows);

}  // namespace breathcam::app
