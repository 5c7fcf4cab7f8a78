// Writes the EDF+ export's test curve (report/edf_sample.h) for a second,
// independent reader (edf_mne_check.py): DIR/sample.edf and, from
// plan_edf_plus, what it must hold in DIR/sample.json.
// Usage: write_edf_sample DIR
#include <nlohmann/json.hpp>

#include <cstdio>
#include <filesystem>

#include "io/error.h"
#include "io/text_file.h"
#include "report/edf_export.h"
#include "report/edf_sample.h"

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: write_edf_sample DIR\n");
    return 2;
  }
  try {
    const std::filesystem::path dir = argv[1];
    std::filesystem::create_directories(dir);
    const auto s = breathcam::test::edf_sample();
    const breathcam::EdfContents c = breathcam::write_edf_plus(
        (dir / "sample.edf").string(), s.curve, s.breaths, s.alarms, s.options);
    nlohmann::ordered_json j;
    j["start_utc"] = c.start_utc;  // the first EDF sample's
    j["t0_s"] = c.t0_s;
    j["sample_rate_hz"] = c.sample_rate_hz;
    j["samples_per_record"] = c.samples_per_record;
    j["records"] = c.records;
    j["data_record_s"] = c.data_record_s;
    j["physical_min_ml"] = c.physical_min_ml;
    j["physical_max_ml"] = c.physical_max_ml;
    j["step_ml"] = c.step_ml;
    j["volume_ml"] = c.volume_ml;
    j["annotations"] = nlohmann::ordered_json::array();
    for (const breathcam::EdfAnnotation& a : c.annotations)
      j["annotations"].push_back(
          {{"t_s", a.t_s},
           {"duration_s", a.duration_s ? nlohmann::ordered_json(*a.duration_s) : nullptr},
           {"text", a.text}});
    breathcam::write_text_file((dir / "sample.json").string(), j.dump(1) + "\n");
  } catch (const breathcam::Error& e) {
    std::fprintf(stderr, "write_edf_sample: %s\n", e.what());
    return 1;
  }
  return 0;
}
