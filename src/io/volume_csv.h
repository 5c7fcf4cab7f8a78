#pragma once
/// volume.csv and truth/volume.csv: header "t_s,volume_ml", one sample a row.
#include <string>
#include <vector>

#include "io/types.h"

namespace breathcam {

std::vector<VolumeSample> read_volume_csv(const std::string& path);
void write_volume_csv(const std::string& path, const std::vector<VolumeSample>& samples);

}  // namespace breathcam
