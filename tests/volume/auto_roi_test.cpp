#include "volume/auto_roi.h"

#include "sim/presets.h"
#include "sim/simulation.h"
#include "test_util.h"

namespace breathcam {
namespace {

// The breathing torso is found; the head beside it, which does not breathe, is left out.
TEST(AutoRoi, FindsTheBreathingTorsoAndNotTheHead) {
  sim::PresetOptions o;
  o.experiments = {1};
  o.duration_s = 8;
  const sim::Preset p = sim::make_preset("paper-table1", o);
  const sim::SimulatedSession s(p.sessions[1].spec);
  auto src = s.frame_source();
  AutoRoiOptions ao;
  ao.seconds = 8;
  const AutoRoi r = find_breathing_roi(*src, s.true_rig(p.board), ao);
  const auto& t = p.sessions[1].spec.scene.phantom;
  EXPECT_LE(r.roi.min.x(), t.center.x() - t.half_length_m + 0.01);  // the feet end
  EXPECT_GE(r.roi.max.x(), t.center.x() + t.half_length_m - 0.01);  // the neck end
  EXPECT_LE(r.roi.min.y(), t.center.y() - t.half_width_m + 0.01);
  EXPECT_GE(r.roi.max.y(), t.center.y() + t.half_width_m - 0.01);
  // The head's centre lies beyond the torso by 0.8 of its radius; it must be outside.
  EXPECT_LT(r.roi.max.x(), t.center.x() + t.half_length_m + 0.8 * t.head_radii.x());
  EXPECT_GT(r.roi.max.z(), t.height_m);
  EXPECT_GT(r.moving_cells, 100);
}

// The paper's smallest breath (exp14, 10 mL) at its 7 fps: few cells pass the
// seed threshold there, and the weakly moving ends of the torso join only
// through the region's growth (grow_t). Before it, nothing was found.
TEST(AutoRoi, FindsASmallBreathAtSevenFps) {
  sim::PresetOptions o;
  o.experiments = {14};
  o.duration_s = 20;
  o.fps = 7;
  const sim::Preset p = sim::make_preset("paper-table1", o);
  const sim::SimulatedSession s(p.sessions[1].spec);
  auto src = s.frame_source();
  const AutoRoi r = find_breathing_roi(*src, s.true_rig(p.board));
  const auto& t = p.sessions[1].spec.scene.phantom;
  EXPECT_LE(r.roi.min.x(), t.center.x() - t.half_length_m + 0.02);
  EXPECT_GE(r.roi.max.x(), t.center.x() + t.half_length_m - 0.02);
  EXPECT_LE(r.roi.min.y(), t.center.y() - t.half_width_m + 0.02);
  EXPECT_GE(r.roi.max.y(), t.center.y() + t.half_width_m - 0.02);
  EXPECT_LT(r.roi.max.x(), t.center.x() + t.half_length_m + 0.8 * t.head_radii.x());
}

TEST(AutoRoi, NothingBreathing) {
  sim::PresetOptions o;
  o.experiments = {1};
  o.duration_s = 3;
  const sim::Preset p = sim::make_preset("paper-table1", o);
  sim::SessionSpec still = p.sessions[1].spec;
  still.ventilator.reset();
  const sim::SimulatedSession s(still);
  auto src = s.frame_source();
  test::expect_error([&] { find_breathing_roi(*src, s.true_rig(p.board)); },
                     {"automatic ROI", "pass --roi"});
}

}  // namespace
}  // namespace breathcam
