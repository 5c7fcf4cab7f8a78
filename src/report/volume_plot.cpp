#include "report/volume_plot.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>
#include <stdexcept>
#include <utility>

#include "io/text_file.h"

namespace breathcam {

namespace {

std::string escape(const std::string& s) {
  std::string o;
  for (char c : s) {
    if (c == '&')
      o += "&amp;";
    else if (c == '<')
      o += "&lt;";
    else if (c == '>')
      o += "&gt;";
    else
      o += c;
  }
  return o;
}

std::string num(const char* f, double v) {
  char b[64];
  std::snprintf(b, sizeof b, f, v);
  return b;
}

// A "nice" tick step (1, 2 or 5 × 10^k) giving about `n` ticks over `range`.
double tick_step(double range, int n) {
  const double raw = range / n, p = std::pow(10, std::floor(std::log10(raw)));
  for (double m : {1.0, 2.0, 5.0})
    if (raw <= m * p) return m * p;
  return 10 * p;
}

double value_at(const std::vector<VolumeSample>& c, double t) {
  auto it = std::lower_bound(c.begin(), c.end(), t,
                             [](const VolumeSample& s, double x) { return s.t_s < x; });
  if (it == c.begin()) return c.front().volume_ml;
  if (it == c.end()) return c.back().volume_ml;
  const VolumeSample &b = *it, &a = *(it - 1);
  return a.volume_ml + (b.volume_ml - a.volume_ml) * (t - a.t_s) / (b.t_s - a.t_s);
}

// Emphasised loop and its span on the time curve.
constexpr const char* kTypicalColour = "#7b2cbf";

// The flow–volume panel at x ∈ [x0, x1], y ∈ [0, H]: title and the indices'
// means at the top, the loops below. Expiration is drawn upward (positive):
// the infant lung function convention of tidal breathing flow–volume loops
// (Bates et al. 2000), so the sign of tidal_flow_ml_s (+ = inspiration) is
// flipped here.
void flow_volume_panel(std::ostringstream& o, const FlowVolumeLoops& f,
                       const std::vector<BreathEvent>& breaths, double x0, double x1, double H) {
  // Plot area [L, R] × [T, B]; the header's lines start at TX.
  const double L = x0 + 80, R = x1 - 20, T = 72, B = H - 45, TX = x0 + 30;
  const auto& idx = f.indices;
  auto mean_sd = [](const std::optional<double>& m, const std::optional<double>& sd) {
    return m ? num("%.2f", *m) + (sd ? " ± " + num("%.2f", *sd) : std::string()) : "n/a";
  };
  o << "<g class=\"fv-panel\">\n<text x=\"" << TX
    << "\" y=\"22\" font-size=\"15\" font-weight=\"bold\">Tidal flow–volume loops</text>\n"
    << "<text x=\"" << TX << "\" y=\"44\">"
    << escape("tPTEF/tE " + mean_sd(idx.tptef_te, idx.tptef_te_sd) + "   VPTEF/VE " +
              mean_sd(idx.vptef_ve, idx.vptef_ve_sd) + "   (n = " + std::to_string(idx.breaths) +
              ")")
    << "</text>\n";
  if (!f.typical) {
    o << "<text x=\"" << (L + R) / 2 << "\" y=\"" << (T + B) / 2
      << "\" text-anchor=\"middle\" fill=\"#666\">" << escape("no flow–volume loop: " + f.note)
      << "</text>\n</g>\n";
    return;
  }
  size_t drawn = 0;
  for (const auto& l : f.loops) drawn += !l.empty();
  const BreathEvent& tb = breaths[*f.typical];
  o << "<text x=\"" << TX << "\" y=\"62\" font-size=\"11\"><tspan fill=\"#999\">grey: all breaths ("
    << drawn << ")</tspan> · <tspan fill=\"" << kTypicalColour << "\" font-weight=\"bold\">"
    << escape("bold: breath " + std::to_string(*f.typical + 1) + ", Vt " + num("%.0f", tb.vt_ml) +
              " mL ≈ median")
    << "</tspan></text>\n";
  // Data ranges: volume from 0 (every loop starts there), flow about 0.
  const double v_lo = std::min(0.0, f.volume_min_ml), v_hi = std::max(f.volume_max_ml, v_lo + 1);
  double e_lo = std::min(0.0, -f.flow_max_ml_s), e_hi = std::max(0.0, -f.flow_min_ml_s);
  if (e_hi - e_lo < 1e-6) e_hi = e_lo + 1;
  const double vp = 0.04 * (v_hi - v_lo), ep = 0.06 * (e_hi - e_lo);
  const double xl = v_lo - vp, xh = v_hi + vp, yl = e_lo - ep, yh = e_hi + ep;
  auto X = [&](double v) { return L + (v - xl) / (xh - xl) * (R - L); };
  auto Y = [&](double e) { return T + (yh - e) / (yh - yl) * (B - T); };  // e: expiratory flow
  const double vs = tick_step(xh - xl, 5), es = tick_step(yh - yl, 6);
  o << "<g stroke=\"#ddd\" stroke-width=\"1\">\n";
  for (double v = std::ceil(xl / vs) * vs; v <= xh + 1e-9; v += vs)
    o << "<line x1=\"" << X(v) << "\" y1=\"" << T << "\" x2=\"" << X(v) << "\" y2=\"" << B
      << "\"/>\n";
  for (double e = std::ceil(yl / es) * es; e <= yh + 1e-9; e += es)
    o << "<line x1=\"" << L << "\" y1=\"" << Y(e) << "\" x2=\"" << R << "\" y2=\"" << Y(e)
      << "\"/>\n";
  o << "</g>\n<rect x=\"" << L << "\" y=\"" << T << "\" width=\"" << R - L << "\" height=\""
    << B - T
    << "\" fill=\"none\" stroke=\"#888\"/>\n"
    // Zero flow (the breath's turning points lie on it) and zero volume.
    << "<line class=\"fv-zero\" x1=\"" << L << "\" y1=\"" << Y(0) << "\" x2=\"" << R << "\" y2=\""
    << Y(0) << "\" stroke=\"#666\" stroke-width=\"1\"/>\n"
    << "<line x1=\"" << X(0) << "\" y1=\"" << T << "\" x2=\"" << X(0) << "\" y2=\"" << B
    << "\" stroke=\"#aaa\" stroke-width=\"1\"/>\n<g fill=\"#333\">\n";
  for (double v = std::ceil(xl / vs) * vs; v <= xh + 1e-9; v += vs)
    o << "<text x=\"" << X(v) << "\" y=\"" << B + 18 << "\" text-anchor=\"middle\">"
      << num("%g", std::abs(v) < 1e-9 * vs ? 0.0 : v) << "</text>\n";
  for (double e = std::ceil(yl / es) * es; e <= yh + 1e-9; e += es)
    o << "<text x=\"" << L - 6 << "\" y=\"" << Y(e) + 4 << "\" text-anchor=\"end\">"
      << num("%g", std::abs(e) < 1e-9 * es ? 0.0 : e) << "</text>\n";
  o << "<text x=\"" << (L + R) / 2 << "\" y=\"" << H - 6
    << "\" text-anchor=\"middle\">volume above the breath's start (mL)</text>\n"
    << "<text x=\"" << x0 + 18 << "\" y=\"" << (T + B) / 2 << "\" transform=\"rotate(-90 "
    << x0 + 18 << ' ' << (T + B) / 2
    << ")\" text-anchor=\"middle\">flow (mL/s), expiration up (+)</text>\n"
    << "</g>\n<g font-size=\"12\" fill=\"#666\">\n<text x=\"" << L + 6 << "\" y=\"" << T + 15
    << "\">↑ expiration</text>\n<text x=\"" << L + 6 << "\" y=\"" << B - 7
    << "\">↓ inspiration</text>\n</g>\n";
  auto points = [&](const std::vector<std::pair<double, double>>& l) {
    std::string p;
    for (const auto& [v, q] : l) p += num("%.1f", X(v)) + ',' + num("%.1f", Y(-q)) + ' ';
    return p;
  };
  o << "<g fill=\"none\" stroke=\"#999\" stroke-width=\"1\" opacity=\"0.5\">\n";
  for (size_t i = 0; i < f.loops.size(); ++i)
    if (!f.loops[i].empty() && i != *f.typical)
      o << "<polyline class=\"fv-loop\" points=\"" << points(f.loops[i]) << "\"/>\n";
  o << "</g>\n";
  const auto& tl = f.loops[*f.typical];
  o << "<polyline class=\"fv-loop fv-typical\" fill=\"none\" stroke=\"" << kTypicalColour
    << "\" stroke-width=\"2.2\" points=\"" << points(tl) << "\"/>\n";
  // PTEF: the loop's point of largest expiratory flow, where the breath has one.
  if (f.flows[*f.typical].ptef_ml_s) {
    const auto pk = std::min_element(
        tl.begin(), tl.end(), [](const auto& a, const auto& b) { return a.second < b.second; });
    if (pk->second < 0) {
      const double px = X(pk->first), py = Y(-pk->second);
      o << "<path class=\"fv-ptef\" d=\"M" << num("%.1f", px) << ',' << num("%.1f", py - 5)
        << "l5,5 -5,5 -5,-5z\" fill=\"" << kTypicalColour << "\"/>\n<text x=\""
        << num("%.1f", px + 8) << "\" y=\"" << num("%.1f", py - 6) << "\" font-size=\"12\" fill=\""
        << kTypicalColour << "\">PTEF</text>\n";
    }
  }
  o << "</g>\n";
}

}  // namespace

FlowVolumeLoops flow_volume_loops(const std::vector<VolumeSample>& c,
                                  const std::vector<BreathEvent>& breaths) {
  FlowVolumeLoops out;
  out.loops.resize(breaths.size());
  if (breaths.empty()) {
    out.note = "no breaths";
    return out;
  }
  std::vector<double> durations;
  for (const BreathEvent& b : breaths) durations.push_back(b.t_end_s - b.t_start_s);
  const double period = typical_breath_period(durations);
  if (!(period > 0)) {
    out.note = "no breath period";
    return out;
  }
  std::vector<double> flow;
  try {
    out.flows = tidal_flow_parameters(c, breaths);
    out.indices = summarise_tidal_flow(out.flows);
    flow = tidal_flow_ml_s(c, period);
  } catch (const std::invalid_argument& e) {
    // A curve the flow refuses: the time plot is still drawn, the panel says why.
    out.flows.clear();
    out.indices = {};
    out.note = std::string("no flow: ") + e.what();
    return out;
  }
  auto cmp = [](const VolumeSample& s, double x) { return s.t_s < x; };
  std::vector<VolumeSample> sc;
  std::vector<double> sf;
  bool any = false;
  for (size_t i = 0; i < breaths.size(); ++i) {
    const BreathEvent& b = breaths[i];
    // The breath's samples and the last one with a flow before it (for the
    // flow at t_start): flow_volume_loop reads nothing else, and a slice keeps
    // a long recording's loops linear in its length.
    size_t lo = std::lower_bound(c.begin(), c.end(), b.t_start_s, cmp) - c.begin();
    const size_t hi =
        std::lower_bound(c.begin(), c.end(), std::nextafter(b.t_end_s, INFINITY), cmp) - c.begin();
    while (lo > 0 && !std::isfinite(flow[--lo])) {
    }
    if (hi <= lo) continue;
    sc.assign(c.begin() + lo, c.begin() + hi);
    sf.assign(flow.begin() + lo, flow.begin() + hi);
    auto loop = flow_volume_loop(sc, sf, b);
    if (loop.size() < 3) continue;
    for (const auto& [v, q] : loop) {
      if (!any) {
        out.volume_min_ml = out.volume_max_ml = v, out.flow_min_ml_s = out.flow_max_ml_s = q;
        any = true;
      }
      out.volume_min_ml = std::min(out.volume_min_ml, v);
      out.volume_max_ml = std::max(out.volume_max_ml, v);
      out.flow_min_ml_s = std::min(out.flow_min_ml_s, q);
      out.flow_max_ml_s = std::max(out.flow_max_ml_s, q);
    }
    out.loops[i] = std::move(loop);
  }
  if (!any) {
    out.note = "no flow (too few samples, or gaps)";
    return out;
  }
  // Emphasised: the breath with a loop whose Vt is nearest the median.
  std::vector<double> vts;
  for (size_t i = 0; i < breaths.size(); ++i)
    if (!out.loops[i].empty()) vts.push_back(breaths[i].vt_ml);
  std::sort(vts.begin(), vts.end());
  const size_t n = vts.size();
  const double median = n % 2 ? vts[n / 2] : 0.5 * (vts[n / 2 - 1] + vts[n / 2]);
  for (size_t i = 0; i < breaths.size(); ++i)
    if (!out.loops[i].empty() &&
        (!out.typical ||
         std::abs(breaths[i].vt_ml - median) < std::abs(breaths[*out.typical].vt_ml - median)))
      out.typical = i;
  return out;
}

std::string volume_plot_svg(const std::vector<VolumeSample>& c, const BreathSummary& b,
                            const std::string& title, const PlotRegions& regions) {
  // The time plot keeps its 1000 px on the left; the loop panel is to its right.
  const double TW = 1000, W = 1440, H = 420, L = 70, R = 20, T = 60, B = 45;
  std::ostringstream o;
  o << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << W << "\" height=\"" << H
    << "\" viewBox=\"0 0 " << W << ' ' << H << "\" font-family=\"sans-serif\" font-size=\"13\">\n"
    << "<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n";
  // "12.3 ± 0.4 unit", the SD left out where it is unknown (a spectral rate).
  auto figure = [](const std::optional<double>& v, const std::optional<double>& sd, const char* f,
                   const char* unit) {
    if (!v) return std::string("n/a");
    return num(f, *v) + (sd ? " ± " + num(f, *sd) : std::string()) + " " + unit;
  };
  std::string figures =
      "RR " + figure(b.rr_bpm, b.rr_sd_bpm, "%.1f", "/min") +
      (b.rr_source == "spectrum" ? " (spectrum)" : "") + "   Vt " +
      figure(b.vt_ml, b.vt_sd_ml, "%.1f", "mL") + "   IT " +
      figure(b.it_s, b.it_sd_s, "%.2f", "s") + "   I:E " +
      (b.ie_ratio && *b.ie_ratio > 0 ? "1:" + num("%.1f", 1 / *b.ie_ratio) : "n/a") + "   (" +
      std::to_string(b.breaths.size()) + " breaths, quality " + num("%.2f", b.quality) + ")";
  const RegionalCurves* rc = regions.curves && regions.curves->thorax_ml.size() == c.size() &&
                                     regions.curves->abdomen_ml.size() == c.size()
                                 ? regions.curves
                                 : nullptr;
  if (rc && regions.summary) {
    const RegionalSummary& g = *regions.summary;
    figures += "   thorax " + figure(g.thorax_share_pct, g.thorax_share_sd_pct, "%.0f", "%") +
               "   TAA " + figure(g.taa_deg, g.taa_sd_deg, "%.0f", "°");
  }
  o << "<text x=\"" << L << "\" y=\"22\" font-size=\"15\" font-weight=\"bold\">" << escape(title)
    << "</text>\n<text x=\"" << L << "\" y=\"44\">" << escape(figures) << "</text>\n";
  const FlowVolumeLoops loops = flow_volume_loops(c, b.breaths);
  flow_volume_panel(o, loops, b.breaths, TW, W, H);
  if (c.size() < 2) return o.str() + "</svg>\n";
  const double t0 = c.front().t_s, t1 = c.back().t_s;
  double v0 = c.front().volume_ml, v1 = v0;
  for (const auto& s : c) v0 = std::min(v0, s.volume_ml), v1 = std::max(v1, s.volume_ml);
  if (v1 - v0 < 1e-6) v1 = v0 + 1;
  const double pad = 0.05 * (v1 - v0);
  const double lo = v0 - pad, hi = v1 + pad;
  auto X = [&](double t) { return L + (t - t0) / (t1 - t0) * (TW - L - R); };
  auto Y = [&](double v) { return T + (hi - v) / (hi - lo) * (H - T - B); };
  // Axes and ticks: time in s, volume in mL above the curve's lowest sample.
  o << "<g stroke=\"#bbb\" stroke-width=\"1\">\n";
  const double ts = tick_step(t1 - t0, 10);
  for (double t = std::ceil(t0 / ts) * ts; t <= t1 + 1e-9; t += ts)
    o << "<line x1=\"" << X(t) << "\" y1=\"" << T << "\" x2=\"" << X(t) << "\" y2=\"" << H - B
      << "\"/>\n";
  const double vs = tick_step(hi - lo, 6);
  for (double v = std::ceil((lo - v0) / vs) * vs; v0 + v <= hi + 1e-9; v += vs)
    o << "<line x1=\"" << L << "\" y1=\"" << Y(v0 + v) << "\" x2=\"" << TW - R << "\" y2=\""
      << Y(v0 + v) << "\"/>\n";
  o << "</g>\n<g fill=\"#333\">\n";
  for (double t = std::ceil(t0 / ts) * ts; t <= t1 + 1e-9; t += ts)
    o << "<text x=\"" << X(t) << "\" y=\"" << H - B + 18 << "\" text-anchor=\"middle\">"
      << num("%g", t) << "</text>\n";
  for (double v = std::ceil((lo - v0) / vs) * vs; v0 + v <= hi + 1e-9; v += vs)
    o << "<text x=\"" << L - 6 << "\" y=\"" << Y(v0 + v) + 4 << "\" text-anchor=\"end\">"
      << num("%g", std::abs(v) < 1e-9 * vs ? 0.0 : v) << "</text>\n";  // not "-0"
  o << "<text x=\"" << (L + TW - R) / 2 << "\" y=\"" << H - 6
    << "\" text-anchor=\"middle\">time (s)</text>\n"
    << "<text x=\"16\" y=\"" << (T + H - B) / 2 << "\" transform=\"rotate(-90 16 "
    << (T + H - B) / 2 << ")\" text-anchor=\"middle\">volume (mL)</text>\n</g>\n";
  if (loops.typical) {
    // The emphasised loop's breath, shaded in its colour behind the curve.
    const BreathEvent& e = b.breaths[*loops.typical];
    const double x0 = std::clamp(X(e.t_start_s), L, TW - R),
                 x1 = std::clamp(X(e.t_end_s), L, TW - R);
    o << "<rect class=\"fv-typical-span\" x=\"" << x0 << "\" y=\"" << T << "\" width=\"" << x1 - x0
      << "\" height=\"" << H - T - B << "\" fill=\"" << kTypicalColour << "\" opacity=\"0.08\"/>\n";
  }
  o << "<polyline fill=\"none\" stroke=\"#222\" stroke-width=\"1.2\" points=\"";
  for (const auto& s : c) o << num("%.1f", X(s.t_s)) << ',' << num("%.1f", Y(s.volume_ml)) << ' ';
  o << "\"/>\n";
  if (rc) {
    // Each region about its own mean, drawn at the whole curve's mean.
    double mean = 0;
    for (const auto& s : c) mean += s.volume_ml / c.size();
    const std::pair<const std::vector<double>*, const char*> lines[] = {
        {&rc->thorax_ml, "#2a9d3a"}, {&rc->abdomen_ml, "#e07b00"}};
    for (const auto& [v, colour] : lines) {
      double m = 0;
      for (double x : *v) m += x / v->size();
      o << "<polyline fill=\"none\" stroke=\"" << colour
        << "\" stroke-width=\"1\" opacity=\"0.85\" points=\"";
      for (size_t i = 0; i < c.size(); ++i)
        o << num("%.1f", X(c[i].t_s)) << ',' << num("%.1f", Y(mean + (*v)[i] - m)) << ' ';
      o << "\"/>\n";
    }
    o << "<text x=\"" << TW - R
      << "\" y=\"22\" text-anchor=\"end\"><tspan fill=\"#222\">whole</tspan> "
         "<tspan fill=\"#2a9d3a\">thorax</tspan> <tspan fill=\"#e07b00\">abdomen</tspan></text>\n";
  }
  for (const auto& e : b.breaths) {
    o << "<circle cx=\"" << X(e.t_start_s) << "\" cy=\"" << Y(value_at(c, e.t_start_s))
      << "\" r=\"3.5\" fill=\"#1f6fd1\"/>\n";
    o << "<circle cx=\"" << X(e.t_peak_s) << "\" cy=\"" << Y(value_at(c, e.t_peak_s))
      << "\" r=\"3.5\" fill=\"#d12f1f\"/>\n";
  }
  o << "</svg>\n";
  return o.str();
}

void write_volume_plot_svg(const std::string& path, const std::vector<VolumeSample>& c,
                           const BreathSummary& b, const std::string& title,
                           const PlotRegions& regions) {
  write_text_file(path, volume_plot_svg(c, b, title, regions));
}

}  // namespace breathcam
