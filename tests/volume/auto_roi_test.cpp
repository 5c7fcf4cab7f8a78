#include "volume/auto_roi.h"

#include <string>
#include <tuple>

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

// Breathing out of step: an infant's chest that sinks as its abdomen rises
// (para01) and an abdomen a quarter of a breath late (async01). Moving with
// the breathing in phase only, the ROI held the abdomen alone (x 0.06–0.25:
// para01's Vt 25.1 mL for 31.6) or the chest alone (0.15–0.36: async01's
// thoraco-abdominal angle 16° for 98°). Every part that moves at any phase
// belongs to it.
TEST(AutoRoi, FindsATorsoBreathingOutOfStep) {
  sim::PresetOptions o;
  o.duration_s = 20;
  const sim::Preset p = sim::make_preset("paradoxical", o);
  for (size_t k : {1, 2}) {
    SCOPED_TRACE(p.sessions[k].name);
    const sim::SimulatedSession s(p.sessions[k].spec);
    auto src = s.frame_source();
    const AutoRoi r = find_breathing_roi(*src, s.true_rig(p.board));
    const auto& t = p.sessions[k].spec.scene.phantom;
    EXPECT_LE(r.roi.min.x(), t.center.x() - t.half_length_m + 0.01);  // the feet end
    EXPECT_GE(r.roi.max.x(), t.center.x() + t.half_length_m - 0.01);  // the neck end
    EXPECT_LT(r.roi.max.x(), t.center.x() + t.half_length_m + 0.8 * t.head_radii.x());
  }
}

// The paper's smallest breath (exp14, 10 mL) at its 7 fps, in the demo's three
// seeds: few cells, or none, pass min_t there, and the torso is found by its
// summed motion and its box's growth by strips. With a seed cell at min_t and
// cell-by-cell growth, seed 3 found nothing and seed 2 part of the torso.
TEST(AutoRoi, FindsASmallBreathAtSevenFps) {
  for (uint64_t seed : {1, 2, 3}) {
    SCOPED_TRACE("seed " + std::to_string(seed));
    sim::PresetOptions o;
    o.experiments = {14};
    o.duration_s = 60;  // the demo's sessions (the search reads the first 20 s)
    o.fps = 7;
    o.seed = seed;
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
}

// A still patient: nothing is found, at 30 fps and at 7 fps over the whole search.
TEST(AutoRoi, NothingBreathing) {
  for (const auto& [fps, seconds, seed] :
       {std::tuple{30.0, 3.0, 1}, {7.0, 20.0, 2}, {7.0, 20.0, 3}}) {
    SCOPED_TRACE(std::to_string(fps) + " fps, seed " + std::to_string(seed));
    sim::PresetOptions o;
    o.experiments = {1};
    o.duration_s = seconds;
    o.fps = fps;
    o.seed = seed;
    const sim::Preset p = sim::make_preset("paper-table1", o);
    sim::SessionSpec still = p.sessions[1].spec;
    still.ventilator.reset();
    const sim::SimulatedSession s(still);
    auto src = s.frame_source();
    test::expect_error([&] { find_breathing_roi(*src, s.true_rig(p.board)); },
                       {"automatic ROI", "pass --roi"});
  }
}

}  // namespace
}  // namespace breathcam
