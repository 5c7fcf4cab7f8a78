#pragma once
// Static shapes of known volume on the paper's rig, shared by both methods' tests.
#include "sim/presets.h"

namespace breathcam::test {

/// The box test: no patient, one 240 × 100 × 60 mm box (1440 mL) on the
/// mattress, and a ROI 30 mm around it. `spec` comes from a paper-table1 session.
struct BoxScene {
  sim::SessionSpec spec;
  Roi roi;
  double truth_ml = 1440.0;
};

inline BoxScene box_scene(sim::SessionSpec spec) {
  spec.ventilator.reset();
  spec.scene.patient = false;
  Roi box;
  box.min = {0.09, -0.20, 0.0};
  box.max = {0.33, -0.10, 0.06};
  spec.scene.boxes.push_back(box);
  BoxScene b{spec, {}};
  b.roi.min = {0.06, -0.23, -0.02};
  b.roi.max = {0.36, -0.07, 0.10};
  return b;
}

}  // namespace breathcam::test
