#include "volume/auto_roi.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <sstream>

#include "io/error.h"
#include "volume/heightfield_volume.h"

namespace breathcam {

namespace {

// Centered moving average of `x` over `w` samples (shrinking at the ends).
std::vector<double> moving_average(const std::vector<double>& x, int w) {
  const int n = static_cast<int>(x.size()), h = std::max(0, w / 2);
  std::vector<double> prefix(n + 1, 0.0), out(n);
  for (int i = 0; i < n; ++i) prefix[i + 1] = prefix[i] + x[i];
  for (int i = 0; i < n; ++i) {
    const int a = std::max(0, i - h), b = std::min(n, i + h + 1);
    out[i] = (prefix[b] - prefix[a]) / (b - a);
  }
  return out;
}

// The χ² with 2 degrees of freedom whose tail, e^(−χ²/2), is the one-sided
// normal tail P(Z > t): a t threshold as a χ²₂ one of the same false-alarm
// chance.
double chi2_of_t(double t) {
  return -2 * std::log(0.5 * std::erfc(t / std::sqrt(2.0)));
}

}  // namespace

AutoRoi find_breathing_roi(FrameSource& source, const Rig& rig, const AutoRoiOptions& o) {
  Roi search;
  search.min = {-o.search_half_m, -o.search_half_m, -0.02};
  search.max = {o.search_half_m, o.search_half_m, 0.6};
  HeightfieldOptions ho;
  ho.cell_m = o.fine_cell_m;
  ho.hole_fill_cells = 2;
  // Offset and radial term only: the search region is most of the bed, and a
  // richer field extrapolated into it from the ring beyond varies from frame
  // to frame the same way in every cell, which the motion test below would
  // take for breathing. (The chosen field aims at the ROI's total, not at
  // each cell.)
  ho.mattress.field_order = 0;
  HeightfieldVolume hv(source.cameras(), rig, search, ho);
  // The coarse grid: blocks of b × b fine cells, averaged (one fine cell holds one sample).
  const int b = std::max(1, static_cast<int>(std::lround(o.cell_m / o.fine_cell_m)));
  const HeightGrid& fine = hv.last_grid();
  HeightGrid g;
  g.cell_m = fine.cell_m * b;
  g.x0 = fine.x0;
  g.y0 = fine.y0;
  g.nx = fine.nx / b;
  g.ny = fine.ny / b;
  g.clear();
  const size_t cells = g.h.size();
  std::vector<std::vector<float>> grids;  // one coarse grid a sample
  std::vector<double> times;
  hv.set_observer([&](const VolumeSample& s, const HeightGrid& fused, double) {
    std::vector<float> coarse(cells, std::nanf(""));
    for (int j = 0; j < g.ny; ++j)
      for (int i = 0; i < g.nx; ++i) {
        float sum = 0;
        int n = 0;
        for (int dj = 0; dj < b; ++dj)
          for (int di = 0; di < b; ++di) {
            const float h = fused.h[fused.index(i * b + di, j * b + dj)];
            if (!std::isnan(h)) {
              sum += h;
              ++n;
            }
          }
        if (n > b * b / 2) coarse[g.index(i, j)] = sum / n;
      }
    grids.push_back(std::move(coarse));
    times.push_back(s.t_s);
  });
  double t0 = -1;
  while (auto f = source.next()) {
    if (t0 < 0) t0 = f->t_s;
    if (f->t_s - t0 > o.seconds) break;
    hv.push(*f);  // samples arrive through the observer
  }
  hv.finish();
  const size_t n = grids.size();
  if (n < 20)
    throw Error("automatic ROI: too few frames (" + std::to_string(n) +
                ") to see breathing; pass --roi");
  const double dt = (times.back() - times.front()) / (n - 1);

  // Each cell's height in the breathing band: minus its slow drift, smoothed.
  const int w_low = std::max(3, static_cast<int>(o.band_low_s / dt)),
            w_high = std::max(1, static_cast<int>(o.band_high_s / dt));
  std::vector<std::vector<double>> band(cells);
  std::vector<double> mean_h(cells, 0.0), global(n, 0.0);
  std::vector<char> body(cells, 0);
  for (size_t c = 0; c < cells; ++c) {
    std::vector<double> x(n);
    int valid = 0;
    for (size_t k = 0; k < n; ++k) {
      const float h = grids[k][c];
      x[k] = std::isnan(h) ? 0.0 : h;
      valid += !std::isnan(h);
      mean_h[c] += x[k] / n;
    }
    if (valid < 0.9 * n || mean_h[c] < o.min_height_m)
      continue;  // not (always) seen, or not on the body
    body[c] = 1;
    const std::vector<double> slow = moving_average(x, w_low);
    for (size_t k = 0; k < n; ++k) x[k] -= slow[k];
    band[c] = moving_average(x, w_high);
    for (size_t k = 0; k < n; ++k) global[k] += band[c][k];
  }
  double gg = 0;
  for (double v : global) gg += v * v;
  if (!(gg > 0)) throw Error("automatic ROI: nothing above the mattress in view; pass --roi");

  // How clearly a signal moves with the breathing, at any phase: regressed on
  // the overall signal g and on its quadrature q (g's time derivative, made
  // orthogonal to it), the two coefficients' t-statistics form a χ² with 2
  // degrees of freedom. A chest that sinks as the abdomen rises (paradoxical
  // breathing) or an abdomen that lags the chest moves with the breathing as
  // much as a torso in step, and belongs to the ROI as much. min_t and
  // grow_t keep their meaning as one-sided normal t's: each becomes the χ²₂
  // of the same false-alarm chance (t 3 ↔ χ 3.63, t 6 ↔ χ 6.43). Band-limited
  // samples are correlated: effective samples, not frames, count; var(β) =
  // σ²/Σg² · n/n_eff with σ² = resid/n.
  const double n_eff = std::max(3.0, static_cast<double>(n) / w_high);
  std::vector<double> quad(n, 0.0);
  for (size_t k = 1; k + 1 < n; ++k) quad[k] = 0.5 * (global[k + 1] - global[k - 1]);
  double qg = 0;
  for (size_t k = 0; k < n; ++k) qg += quad[k] * global[k];
  double qq = 0;
  for (size_t k = 0; k < n; ++k) {
    quad[k] -= qg / gg * global[k];
    qq += quad[k] * quad[k];
  }
  const double min_chi2 = chi2_of_t(o.min_t);
  const double join_chi2 = chi2_of_t(std::min(o.grow_t, o.min_t));
  auto chi2_on_global = [&](const std::vector<double>& x) {
    double xg = 0, xq = 0, xx = 0;
    for (size_t k = 0; k < n; ++k) {
      xg += x[k] * global[k];
      xq += x[k] * quad[k];
      xx += x[k] * x[k];
    }
    const double bg = xg / gg, bq = qq > 0 ? xq / qq : 0.0;
    const double resid = std::max(0.0, xx - bg * xg - bq * xq);
    if (!(resid > 0)) return 0.0;
    // χ² = βg²·Σg²/σ²_β + βq²·Σq²/σ²_β, σ²_β = resid / n_eff.
    return (bg * xg + bq * xq) * n_eff / resid;
  };
  auto sum_band = [&](const std::vector<size_t>& members) {
    std::vector<double> s(n, 0.0);
    for (size_t c : members)
      for (size_t k = 0; k < n; ++k) s[k] += band[c][k];
    return s;
  };
  // Each cell's evidence of moving with the breathing.
  std::vector<char> joins(cells, 0);
  for (size_t c = 0; c < cells; ++c)
    if (body[c] && chi2_on_global(band[c]) > join_chi2) joins[c] = 1;
  // Regions: 4-connected cells at t > grow_t. A region counts when its summed
  // motion has t > min_t (the few cells that pass grow_t by chance, in noise,
  // are seldom neighbours, and their sum's share of the overall signal lifts
  // its t by about √(m·n_eff/N) for m of N body cells, under 2 for ten): the
  // torso is one surface, and a small breath at a low frame rate shows in the
  // region long before any one cell passes min_t. Every region that counts is
  // in: a paradoxical chest and the abdomen it moves against are two regions,
  // parted by the line where their motions cancel.
  std::vector<int> label(cells, -1);
  std::vector<size_t> breathing_cells, members, stack;
  for (size_t c = 0; c < cells; ++c) {
    if (!joins[c] || label[c] >= 0) continue;
    members.clear();
    stack.assign(1, c);
    label[c] = static_cast<int>(c);
    while (!stack.empty()) {
      const size_t q = stack.back();
      stack.pop_back();
      members.push_back(q);
      const int i = static_cast<int>(q % g.nx), j = static_cast<int>(q / g.nx);
      const int ni[4] = {i - 1, i + 1, i, i}, nj[4] = {j, j, j - 1, j + 1};
      for (int k = 0; k < 4; ++k) {
        if (ni[k] < 0 || nj[k] < 0 || ni[k] >= g.nx || nj[k] >= g.ny) continue;
        const size_t r = g.index(ni[k], nj[k]);
        if (joins[r] && label[r] < 0) {
          label[r] = static_cast<int>(c);
          stack.push_back(r);
        }
      }
    }
    if (members.size() < 4) continue;
    if (chi2_on_global(sum_band(members)) > min_chi2)
      breathing_cells.insert(breathing_cells.end(), members.begin(), members.end());
  }
  if (breathing_cells.empty())
    throw Error("automatic ROI: found no region moving with breathing in the first " +
                std::to_string(static_cast<int>(times.back() - times.front())) + " s; pass --roi");
  AutoRoi out;
  out.moving_cells = static_cast<int>(breathing_cells.size());
  out.seconds_used = times.back() - times.front();
  int i0 = g.nx, i1 = -1, j0 = g.ny, j1 = -1;  // the region's box, cell indices (inclusive)
  for (size_t c : breathing_cells) {
    const int i = static_cast<int>(c % g.nx), j = static_cast<int>(c / g.nx);
    i0 = std::min(i0, i);
    i1 = std::max(i1, i);
    j0 = std::min(j0, j);
    j1 = std::max(j1, j);
  }
  // The box grows by strips: a row of body cells along a side of the box
  // joins when, summed, it moves with the breathing at t > grow_t. The torso is one
  // surface, and its weakly moving parts (the ends of a small breath's torso,
  // the saddle between chest and abdomen) show as a strip long before they
  // do cell by cell: a strip of m cells has about √m times a cell's t. A
  // still head or the mattress beyond stops the growth.
  auto strip_chi2 = [&](int ia, int ib, int ja, int jb) {
    members.clear();
    for (int j = ja; j <= jb; ++j)
      for (int i = ia; i <= ib; ++i)
        if (body[g.index(i, j)]) members.push_back(g.index(i, j));
    return members.empty() ? 0.0 : chi2_on_global(sum_band(members));
  };
  for (bool grew = true; grew;) {
    grew = false;
    if (i0 > 0 && strip_chi2(i0 - 1, i0 - 1, j0, j1) > join_chi2) --i0, grew = true;
    if (i1 + 1 < g.nx && strip_chi2(i1 + 1, i1 + 1, j0, j1) > join_chi2) ++i1, grew = true;
    if (j0 > 0 && strip_chi2(i0, i1, j0 - 1, j0 - 1) > join_chi2) --j0, grew = true;
    if (j1 + 1 < g.ny && strip_chi2(i0, i1, j1 + 1, j1 + 1) > join_chi2) ++j1, grew = true;
  }
  const double x0 = g.x0 + i0 * g.cell_m, x1 = g.x0 + (i1 + 1) * g.cell_m;
  const double y0 = g.y0 + j0 * g.cell_m, y1 = g.y0 + (j1 + 1) * g.cell_m;
  double top = 0;
  // The whole body inside the box is in, up to its highest point.
  for (size_t c = 0; c < cells; ++c) {
    const int i = static_cast<int>(c % g.nx), j = static_cast<int>(c / g.nx);
    const double x = g.x0 + (i + 0.5) * g.cell_m, y = g.y0 + (j + 0.5) * g.cell_m;
    if (x > x0 && x < x1 && y > y0 && y < y1) top = std::max(top, mean_h[c]);
  }
  out.roi.min = {x0 - o.margin_m, y0 - o.margin_m, -0.02};
  out.roi.max = {x1 + o.margin_m, y1 + o.margin_m, top + 0.05};
  return out;
}

}  // namespace breathcam
