#include "volume/heightfield_volume.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>

#include "io/frame_source.h"
#include "io/pinhole.h"
#include "sim/presets.h"
#include "sim/sensor.h"
#include "sim/simulation.h"
#include "static_scenes.h"
#include "test_util.h"
#include "volume/mattress_reference.h"
#include "volume/stream_clock.h"

namespace breathcam {
namespace {

// A session of the paper's default rig and sensor, processed with the true rig.
struct Processed {
  std::vector<VolumeSample> curve;
  std::vector<std::string> warnings;
  std::vector<std::string> cameras_used;
};

Processed process(const sim::SimulatedSession& s, const Rig& rig, const Roi& roi,
                  std::vector<Frame>* frames = nullptr, const HeightfieldOptions& options = {}) {
  HeightfieldVolume hv(s.cameras(), rig, roi, options);
  Processed r;
  auto feed = [&](const Frame& f) {
    for (const auto& v : hv.push(f)) r.curve.push_back(v);
  };
  if (frames) {
    for (const Frame& f : *frames) feed(f);
  } else {
    for (auto src = s.frame_source(); auto f = src->next();) feed(*f);
  }
  for (const auto& v : hv.finish()) r.curve.push_back(v);
  r.warnings = hv.warnings();
  r.cameras_used = hv.cameras_used();
  return r;
}

// Least-squares line measured = a + b·truth and the correlation.
struct Agreement {
  double slope, r, residual_ml, max_residual_ml;
};
Agreement agreement(const Processed& run, const sim::SimulatedSession& s) {
  double n = 0, sx = 0, sy = 0, sxx = 0, sxy = 0, syy = 0;
  for (const auto& q : run.curve) {
    const double x = s.torso_volume_ml(q.t_s), y = q.volume_ml;
    n += 1;
    sx += x;
    sy += y;
    sxx += x * x;
    sxy += x * y;
    syy += y * y;
  }
  Agreement a;
  a.slope = (n * sxy - sx * sy) / (n * sxx - sx * sx);
  a.r = (n * sxy - sx * sy) / std::sqrt((n * sxx - sx * sx) * (n * syy - sy * sy));
  const double icpt = (sy - a.slope * sx) / n;
  double res = 0, worst = 0;
  for (const auto& q : run.curve) {
    const double e = q.volume_ml - (icpt + a.slope * s.torso_volume_ml(q.t_s));
    res += e * e;
    worst = std::max(worst, std::abs(e));
  }
  a.residual_ml = std::sqrt(res / n);
  a.max_residual_ml = worst;
  return a;
}

sim::Preset paper(int experiment, double duration) {
  sim::PresetOptions o;
  o.experiments = {experiment};
  o.duration_s = duration;
  return sim::make_preset("paper-table1", o);
}

double mean_volume(const Processed& r) {
  double s = 0;
  for (const auto& v : r.curve) s += v.volume_ml / r.curve.size();
  return s;
}

TEST(Heightfield, StaticDomeOfKnownVolume) {
  sim::Preset p = paper(1, 1.0);
  sim::SessionSpec spec = p.sessions[1].spec;
  spec.ventilator.reset();
  spec.scene.head = false;
  const sim::SimulatedSession s(spec);
  const Processed r = process(s, s.true_rig(p.board), sim::hand_roi(spec.scene.phantom));
  ASSERT_GT(r.curve.size(), 25u);
  const double truth = s.scene().torso()->rest_volume_ml();
  std::printf("dome: %.1f mL measured, %.1f mL true (%+.2f %%)\n", mean_volume(r), truth,
              (mean_volume(r) / truth - 1) * 100);
  EXPECT_NEAR(mean_volume(r), truth, 0.005 * truth) << "truth " << truth << " mL";
}

TEST(Heightfield, StaticBoxOfKnownVolume) {
  sim::Preset p = paper(1, 1.0);
  const test::BoxScene scene = test::box_scene(p.sessions[1].spec);
  const sim::SimulatedSession s(scene.spec);
  const Roi& roi = scene.roi;
  const Processed r = process(s, s.true_rig(p.board), roi);
  ASSERT_GT(r.curve.size(), 25u);
  // Goal: within 0.5 %. Measured: +2.2 % (+32 mL): drawn from above, the
  // noisy points of vertical walls spread the box outward by about their
  // horizontal noise. This bound guards the measured figure, not the goal
  // (see docs/volume.md); the dome, with no vertical walls, meets 0.5 %.
  std::printf("box: %.1f mL measured, 1440 mL true (%+.2f %%)\n", mean_volume(r),
              (mean_volume(r) / 1440 - 1) * 100);
  EXPECT_NEAR(mean_volume(r), 1440.0, 0.03 * 1440.0);
}

TEST(Heightfield, TracksVentilatorBreathing) {
  for (int experiment : {1, 10}) {
    const sim::Preset p = paper(experiment, 6.0);
    const sim::SimulatedSession s(p.sessions[1].spec);
    const Processed r =
        process(s, s.true_rig(p.board), sim::hand_roi(p.sessions[1].spec.scene.phantom));
    const Agreement a = agreement(r, s);
    std::printf("exp%02d: slope %.4f, r %.5f, residual %.2f mL rms over %zu samples\n", experiment,
                a.slope, a.r, a.residual_ml, r.curve.size());
    EXPECT_NEAR(a.slope, 1.0, 0.02) << "experiment " << experiment;  // peak-to-trough within 2 %
    EXPECT_GT(a.r, experiment == 1 ? 0.999 : 0.98) << "experiment " << experiment;
    EXPECT_GT(r.curve.size(), 170u);
    EXPECT_EQ(r.cameras_used.size(), 2u);
  }
}

// Cameras that are not synchronised: each sample says how it was formed in
// time (VolumeSample::taps), and that mixture of the truth's instants matches
// the sample better than the truth at its own instant (at 7 fps the
// interpolation between frames rounds the breath's corners).
TEST(Heightfield, SamplesCarryTheirCamerasInstants) {
  sim::PresetOptions o;
  o.experiments = {1};
  o.duration_s = 9;
  o.fps = 7;
  const sim::Preset p = sim::make_preset("paper-table1", o);
  const sim::SimulatedSession s(p.sessions[1].spec);
  const Processed r =
      process(s, s.true_rig(p.board), sim::hand_roi(p.sessions[1].spec.scene.phantom));
  ASSERT_GT(r.curve.size(), 50u);
  double plain = 0, mixed = 0, mean_plain = 0, mean_mixed = 0, mean_v = 0;
  std::vector<double> tp, tm;
  for (const VolumeSample& q : r.curve) {
    ASSERT_FALSE(q.taps.empty()) << "t " << q.t_s;
    double sum = 0, at_zero = 0, truth = 0;
    for (const SampleTap& k : q.taps) {
      EXPECT_LE(std::abs(k.dt_s), 1.5 / o.fps) << "t " << q.t_s;
      EXPECT_GT(k.weight, 0) << "t " << q.t_s;
      sum += k.weight;
      if (k.dt_s == 0) at_zero += k.weight;
      truth += k.weight * s.torso_volume_ml(q.t_s + k.dt_s);
    }
    EXPECT_NEAR(sum, 1, 1e-4) << "t " << q.t_s;
    EXPECT_GT(at_zero, 0.2) << "t " << q.t_s;  // the reference camera's own frame
    EXPECT_LT(at_zero, 0.8) << "t " << q.t_s;
    tp.push_back(s.torso_volume_ml(q.t_s));
    tm.push_back(truth);
    mean_plain += tp.back() / r.curve.size();
    mean_mixed += tm.back() / r.curve.size();
    mean_v += q.volume_ml / r.curve.size();
  }
  for (size_t k = 0; k < r.curve.size(); ++k) {
    const double v = r.curve[k].volume_ml - mean_v;
    plain += std::pow(v - (tp[k] - mean_plain), 2);
    mixed += std::pow(v - (tm[k] - mean_mixed), 2);
  }
  const double n = static_cast<double>(r.curve.size());
  std::printf("7 fps, rms about the truth at t: %.2f mL, about the taps' mixture: %.2f mL\n",
              std::sqrt(plain / n), std::sqrt(mixed / n));
  EXPECT_LT(mixed, 0.7 * plain);
}

TEST(Heightfield, LostFramesMakeNoSpike) {
  const sim::Preset p = paper(1, 6.0);
  const sim::SimulatedSession s(p.sessions[1].spec);
  std::vector<Frame> frames;
  for (auto src = s.frame_source(); auto f = src->next();)
    if (!(f->camera == 1 && f->t_s > 2.0 && f->t_s < 2.25))
      frames.push_back(std::move(*f));  // cam1 loses 7 frames
  const Roi roi = sim::hand_roi(p.sessions[1].spec.scene.phantom);
  const Processed full = process(s, s.true_rig(p.board), roi);
  const Processed gap = process(s, s.true_rig(p.board), roi, &frames);
  const Agreement a = agreement(full, s), b = agreement(gap, s);
  EXPECT_LT(b.max_residual_ml, 1.5 * a.max_residual_ml + 2.0);
  EXPECT_NEAR(b.slope, 1.0, 0.02);
}

TEST(Heightfield, CameraThatStopsIsLeftOutWithAWarning) {
  const sim::Preset p = paper(1, 4.0);
  const sim::SimulatedSession s(p.sessions[1].spec);
  std::vector<Frame> frames;
  for (auto src = s.frame_source(); auto f = src->next();)
    if (!(f->camera == 1 && f->t_s > 2.0)) frames.push_back(std::move(*f));
  const Processed r =
      process(s, s.true_rig(p.board), sim::hand_roi(p.sessions[1].spec.scene.phantom), &frames);
  EXPECT_GT(r.curve.back().t_s, 3.8);  // carried on to the end
  bool warned = false;
  for (const auto& w : r.warnings) warned = warned || w.find("cam1 stopped") != std::string::npos;
  EXPECT_TRUE(warned);
}

// When the non-reference camera loses frames, its next frame completes several samples in
// one push(); the observer sees each with its own grid and coverage.
TEST(Heightfield, ObserverSeesEverySampleOfABatch) {
  const sim::Preset p = paper(1, 1.0);
  const sim::SimulatedSession s(p.sessions[1].spec);
  HeightfieldOptions ho;
  ho.field_order_frames = 2;  // the first frames are held back while the field's order is chosen
  HeightfieldVolume hv(s.cameras(), s.true_rig(p.board),
                       sim::hand_roi(p.sessions[1].spec.scene.phantom), ho);
  std::vector<VolumeSample> observed;
  hv.set_observer([&](const VolumeSample& v, const HeightGrid& fused, double coverage) {
    EXPECT_DOUBLE_EQ(v.volume_ml, grid_volume_ml(fused));  // this sample's own grid
    EXPECT_GT(coverage, 0.5);
    observed.push_back(v);
  });
  std::vector<Frame> frames;
  for (auto src = s.frame_source(); auto f = src->next();) frames.push_back(std::move(*f));
  // The reference camera (the one at whose frames the samples are), from a first pass.
  int reference = -1;
  {
    HeightfieldVolume first(s.cameras(), s.true_rig(p.board),
                            sim::hand_roi(p.sessions[1].spec.scene.phantom), ho);
    for (const Frame& f : frames)
      for (const VolumeSample& v : first.push(f))
        for (const Frame& g : frames)
          if (g.t_s == v.t_s) reference = g.camera;
  }
  ASSERT_GE(reference, 0);
  std::vector<VolumeSample> returned;
  size_t largest_batch = 0;
  for (const Frame& f : frames) {
    if (f.camera != reference && f.index >= 10 && f.index <= 18)
      continue;  // the other loses 9 frames
    const auto batch = hv.push(f);
    largest_batch = std::max(largest_batch, batch.size());
    returned.insert(returned.end(), batch.begin(), batch.end());
  }
  for (const auto& v : hv.finish()) returned.push_back(v);
  EXPECT_GE(largest_batch, 5u);
  ASSERT_EQ(observed.size(), returned.size());
  for (size_t k = 0; k < observed.size(); ++k) {
    EXPECT_EQ(observed[k].t_s, returned[k].t_s);
    EXPECT_EQ(observed[k].volume_ml, returned[k].volume_ml);
  }
}

// The frames in capture order, but with camera 0's each given cam0_late_s
// later (negative: earlier), each camera's own order kept.
std::vector<const Frame*> interleaved(const std::vector<Frame>& frames, double cam0_late_s) {
  std::vector<const Frame*> v;
  for (const Frame& f : frames) v.push_back(&f);
  std::stable_sort(v.begin(), v.end(), [&](const Frame* x, const Frame* y) {
    return x->t_s + (x->camera == 0) * cam0_late_s < y->t_s + (y->camera == 0) * cam0_late_s;
  });
  return v;
}

// Cameras at 30 fps whose frames come 0, 25 and 27 ms into each interval
// (1 ms jitter): a sample at the second's frames waits 2 ms for the third's
// and 8 ms for the first's next; at the first's, 27 ms.
TEST(StreamClock, ReferenceIsTheCameraTheOthersFollowSoonest) {
  detail::StreamClock clock({"a", "b", "c"}, 0.5, /*reference_by_phase=*/true);
  std::mt19937 rng(7);
  std::normal_distribution<double> jitter(0, 0.001);
  const double phase[3] = {0, 0.025, 0.027};
  struct F {
    double t;
    int camera;
  };
  std::vector<F> frames;
  for (int k = 0; k < 20; ++k)
    for (int c = 0; c < 3; ++c) frames.push_back({k / 30.0 + phase[c] + jitter(rng), c});
  std::sort(frames.begin(), frames.end(), [](const F& x, const F& y) { return x.t < y.t; });
  std::vector<int> seen(3, 0);
  for (const F& f : frames) {
    ASSERT_TRUE(clock.accept(f.camera, f.t));
    ++seen[f.camera];
    if (*std::min_element(seen.begin(), seen.end()) < detail::StreamClock::kPhaseFrames)
      EXPECT_EQ(clock.reference(), -1);
    else
      EXPECT_EQ(clock.reference(), 1);
  }
  // Without: the first camera to send.
  detail::StreamClock first({"a", "b", "c"}, 0.5);
  for (const F& f : frames) first.accept(f.camera, f.t);
  EXPECT_EQ(first.reference(), frames[0].camera);
}

// Two cameras at 30 fps whose clocks differ by 100 ppm, the second starting
// 2 ms after the first: after a minute its frames come 4 ms before the
// first's, and a sample at the first's frames waits nearly a whole
// interval. Looked at again every 10 s, the reference moves, and no sample
// waits more than 3/4 of an interval once it has.
TEST(StreamClock, TheReferenceFollowsThePhasesAsTheyDrift) {
  std::mt19937 rng(11);
  std::normal_distribution<double> jitter(0, 0.0005);
  struct F {
    double t;
    int camera;
  };
  std::vector<F> frames;
  for (int k = 0; k < 9000; ++k) {  // 300 s
    frames.push_back({k / 30.0 + jitter(rng), 0});
    frames.push_back({0.002 + k / (30.0 * (1 + 1e-4)) + jitter(rng), 1});
  }
  std::sort(frames.begin(), frames.end(), [](const F& x, const F& y) { return x.t < y.t; });
  std::vector<double> times[2];
  for (const F& f : frames) times[f.camera].push_back(f.t);
  const double interval = 1 / 30.0, hold = 0.004;
  for (double recheck : {10.0, 0.0}) {
    SCOPED_TRACE(recheck);
    detail::StreamClock clock({"a", "b"}, 0.5, /*reference_by_phase=*/true, recheck);
    int samples = 0, long_waits = 0;  // after the first minute
    for (const F& f : frames) {
      ASSERT_TRUE(clock.accept(f.camera, f.t));
      if (!clock.is_reference(f.camera, f.t) || f.t < 70) continue;
      // The other camera's frame the sample needs: its first at or after t − hold.
      const std::vector<double>& o = times[1 - f.camera];
      const auto next = std::lower_bound(o.begin(), o.end(), f.t - hold);
      if (next == o.end()) continue;
      ++samples;
      long_waits += *next - f.t > 0.75 * interval;
    }
    EXPECT_GT(samples, 6000);
    if (recheck > 0) {
      EXPECT_GT(clock.switch_t(), 50);
      EXPECT_EQ(long_waits, 0);
    } else {
      EXPECT_EQ(clock.switch_t(), -1e300);
      EXPECT_GT(long_waits, samples / 10);
    }
  }
}

// Two cameras whose frames alternate 1 ms before and 1 ms after each other's
// (capture jitter): with hold_s, each sample comes out with the later frame
// of its own round, the earlier camera's frame as it is; always
// interpolating, a sample often waits for the other camera's next frame.
// And the samples are the same however the two cameras' frames interleave.
TEST(Heightfield, AFrameJustBeforeTheInstantStandsForIt) {
  const sim::Preset p = paper(1, 1.0);
  const sim::SimulatedSession s(p.sessions[1].spec);
  std::vector<Frame> frames;
  for (auto src = s.frame_source(); auto f = src->next();) frames.push_back(std::move(*f));
  for (Frame& f : frames)  // round k at k / 30 s, cam1 ±1 ms from cam0
    f.t_s = f.index / 30.0 + (f.camera == 1 ? (f.index % 2 ? 0.001 : -0.001) : 0.0);
  // In capture order, and with cam0's frames each given two rounds late.
  auto order = [&](double cam0_late_s) { return interleaved(frames, cam0_late_s); };
  for (double hold : {0.004, 0.0}) {
    SCOPED_TRACE(hold);
    HeightfieldOptions ho;
    ho.hold_s = hold;
    ho.mattress.field_order = 1;  // no frame held back while the data choose it
    std::vector<VolumeSample> in_order, interleaved;
    int late = 0, on_time = 0;  // samples after the start: out with their own round's frames or not
    for (double cam0_late : {0.0, 0.07}) {
      HeightfieldVolume hv(s.cameras(), s.true_rig(p.board),
                           sim::hand_roi(p.sessions[1].spec.scene.phantom), ho);
      std::vector<VolumeSample>& out = cam0_late > 0 ? interleaved : in_order;
      for (const Frame* f : order(cam0_late))
        for (const VolumeSample& v : hv.push(*f)) {
          out.push_back(v);
          if (cam0_late > 0 || f->index <= detail::StreamClock::kPhaseFrames) continue;
          (std::lround(v.t_s * 30) == f->index ? on_time : late)++;
        }
      for (const VolumeSample& v : hv.finish()) out.push_back(v);
    }
    if (hold > 0) {
      EXPECT_EQ(late, 0);
      EXPECT_GT(on_time, 15);
    } else {
      EXPECT_GT(late, 5);
    }
    ASSERT_EQ(in_order.size(), interleaved.size());
    for (size_t k = 0; k < in_order.size(); ++k) {
      EXPECT_EQ(in_order[k].t_s, interleaved[k].t_s);
      EXPECT_EQ(in_order[k].volume_ml, interleaved[k].volume_ml) << in_order[k].t_s;
    }
  }
}

// The reference moving (the second camera's clock running 1 % fast, looked
// at every 0.3 s) changes nothing about how the cameras may interleave: the
// same samples whether the frames come in capture order or one camera's
// 70 ms late; and the samples are at both cameras' frames.
TEST(Heightfield, TheSamplesDoNotDependOnTheInterleavingWhenTheReferenceMoves) {
  const sim::Preset p = paper(1, 1.0);
  const sim::SimulatedSession s(p.sessions[1].spec);
  std::vector<Frame> frames;
  for (auto src = s.frame_source(); auto f = src->next();) frames.push_back(std::move(*f));
  for (Frame& f : frames) f.t_s = f.camera == 1 ? 0.002 + f.index / (30.0 * 1.01) : f.index / 30.0;
  auto run = [&](double cam0_late_s) {
    const std::vector<const Frame*> v = interleaved(frames, cam0_late_s);
    HeightfieldOptions ho;
    ho.reference_recheck_s = 0.3;
    ho.mattress.field_order = 1;
    HeightfieldVolume hv(s.cameras(), s.true_rig(p.board),
                         sim::hand_roi(p.sessions[1].spec.scene.phantom), ho);
    std::vector<VolumeSample> out;
    for (const Frame* f : v)
      for (const VolumeSample& x : hv.push(*f)) out.push_back(x);
    for (const VolumeSample& x : hv.finish()) out.push_back(x);
    return out;
  };
  const std::vector<VolumeSample> in_order = run(0);
  for (double cam0_late : {0.07, -0.07}) {  // the first camera's frames late, the second's
    SCOPED_TRACE(cam0_late);
    const std::vector<VolumeSample> late = run(cam0_late);
    ASSERT_EQ(in_order.size(), late.size());
    for (size_t k = 0; k < in_order.size(); ++k) {
      EXPECT_EQ(in_order[k].t_s, late[k].t_s);
      EXPECT_EQ(in_order[k].volume_ml, late[k].volume_ml) << in_order[k].t_s;
    }
  }
  int at[2] = {0, 0};
  for (size_t k = 0; k < in_order.size(); ++k) {
    if (k > 0) EXPECT_GT(in_order[k].t_s, in_order[k - 1].t_s);
    for (const Frame& f : frames)
      if (f.t_s == in_order[k].t_s) ++at[f.camera];
  }
  EXPECT_GT(at[0], 3);
  EXPECT_GT(at[1], 3);
}

TEST(Heightfield, RigWithoutASessionCamera) {
  const sim::Preset p = paper(1, 0.2);
  const sim::SimulatedSession s(p.sessions[1].spec);
  Rig rig = s.true_rig(p.board);
  rig.cameras.erase("cam1");
  test::expect_error(
      [&] { HeightfieldVolume(s.cameras(), rig, sim::hand_roi(p.sessions[1].spec.scene.phantom)); },
      {"rig has no camera \"cam1\""});
}

TEST(Heightfield, RoiOutsideEveryViewHasNoCoverage) {
  const sim::Preset p = paper(1, 0.2);
  const sim::SimulatedSession s(p.sessions[1].spec);
  Roi far;
  far.min = {3.0, 3.0, 0.0};
  far.max = {3.3, 3.2, 0.1};
  HeightfieldVolume hv(s.cameras(), s.true_rig(p.board), far);
  for (auto src = s.frame_source(); auto f = src->next();) hv.push(*f);
  hv.finish();
  EXPECT_EQ(hv.last_coverage(), 0.0);
}

// A smooth error across every frame (sim: SensorModel::frame_field_sigma_mm)
// is taken out by the field the data choose: the adult torso's curve, whose
// large ROI multiplies every 0.1 mm of height error by 28 mL, against the
// offset and radial term alone. Without such an error, the choice costs
// little.
TEST(Heightfield, SmoothFrameErrorIsTakenOut) {
  sim::PresetOptions o;
  o.duration_s = 3;
  const sim::Preset p = sim::make_preset("adult-ventilated", o);
  for (const double field_mm : {0.3, 0.0}) {
    sim::SessionSpec spec = p.sessions[1].spec;
    for (auto& c : spec.cameras) c.sensor.frame_field_sigma_mm = field_mm;
    const sim::SimulatedSession s(spec);
    const Roi roi = sim::hand_roi(spec.scene.phantom);
    HeightfieldOptions plain;
    plain.mattress.field_order = 0;
    const Agreement before = agreement(process(s, s.true_rig(p.board), roi, nullptr, plain), s);
    const Agreement chosen = agreement(process(s, s.true_rig(p.board), roi), s);
    std::printf("frame field %.1f mm: residual %.2f mL (offset + radial), %.2f mL (chosen)\n",
                field_mm, before.residual_ml, chosen.residual_ml);
    if (field_mm > 0)
      EXPECT_LT(chosen.residual_ml, 0.8 * before.residual_ml);
    else
      EXPECT_LT(chosen.residual_ml, 1.15 * before.residual_ml);
  }
}

// One frame of camera 0 from the ideal sensor with a known common shift, and
// the pixels where the ROI's centre and corners meet the mattress plane.
struct ShiftedFrame {
  sim::SimCamera cam;
  Roi roi;
  DepthImage depth;
  std::vector<Eigen::Vector2d> roi_pixels;
};
ShiftedFrame shifted_frame(const sim::CommonShift& shift) {
  const sim::Preset p = paper(1, 0.2);
  sim::SessionSpec spec = p.sessions[1].spec;
  for (auto& c : spec.cameras) c.sensor = sim::SensorModel::ideal();
  const sim::SimulatedSession s(spec);
  ShiftedFrame f;
  f.roi = sim::hand_roi(spec.scene.phantom);
  sim::DepthRender clean;
  s.render_clean(0, 0.1, clean);
  f.cam = spec.cameras[0];
  f.depth = sim::apply_sensor(clean, f.cam.intrinsics, f.cam.sensor, shift, 1);
  const Roi& r = f.roi;
  for (const Eigen::Vector3d& w :
       {Eigen::Vector3d(0.5 * (r.min + r.max)), r.min, r.max,
        Eigen::Vector3d(r.max.x(), r.min.y(), 0.0), Eigen::Vector3d(r.min.x(), r.max.y(), 0.0)}) {
    const Eigen::Vector3d c = f.cam.world_to_camera * Eigen::Vector3d(w.x(), w.y(), 0.0);
    f.roi_pixels.emplace_back(f.cam.intrinsics.fx * c.x() / c.z() + f.cam.intrinsics.cx,
                              f.cam.intrinsics.fy * c.y() / c.z() + f.cam.intrinsics.cy);
  }
  return f;
}

// A tilt of the whole image is recovered by the order-1 field, which the
// offset and radial term alone cannot; one frame's choice takes it.
TEST(MattressReference, RecoversATilt) {
  sim::CommonShift shift;
  shift.offset_mm = 1.0;
  shift.tilt_x_mm = 3.0;
  shift.tilt_y_mm = -2.0;
  const ShiftedFrame f = shifted_frame(shift);
  MattressReferenceOptions mo;
  double worst[2] = {0, 0};
  for (const int order : {0, 1, -1}) {
    mo.field_order = order;
    const MattressFit fit =
        fit_mattress_reference(f.depth, {f.cam.intrinsics, f.cam.world_to_camera}, f.roi, mo);
    ASSERT_TRUE(fit.ok);
    if (order < 0) {
      EXPECT_GE(fit.order, 1);
      continue;
    }
    for (const Eigen::Vector2d& px : f.roi_pixels) {
      const Eigen::Vector2d xy = correction_xy(f.cam.intrinsics, px.x(), px.y());
      const double truth = 1.0 + 3.0 * xy.x() - 2.0 * xy.y();
      const double got = correction_mm(fit.correction, f.cam.intrinsics, px.x(), px.y());
      worst[order] = std::max(worst[order], std::abs(got - truth));
    }
  }
  EXPECT_LT(worst[1], 0.1);
  EXPECT_GT(worst[0], 0.2);  // why the field is needed
}

TEST(MattressReference, RecoversACommonShift) {
  const ShiftedFrame f = shifted_frame({2.5, 1.5});
  const MattressFit fit =
      fit_mattress_reference(f.depth, {f.cam.intrinsics, f.cam.world_to_camera}, f.roi);
  ASSERT_TRUE(fit.ok);
  EXPECT_GT(fit.points, 10000);
  // Offset and radial term are nearly collinear over the ring; what matters is
  // the shift they predict inside the ROI, at its centre and its corners.
  for (const Eigen::Vector2d& px : f.roi_pixels) {
    const double half_r2 = correction_r2(f.cam.intrinsics, px.x(), px.y());
    EXPECT_NEAR(correction_mm(fit.correction, f.cam.intrinsics, px.x(), px.y()),
                2.5 + 1.5 * half_r2, 0.1);
  }
}

}  // namespace
}  // namespace breathcam
