#include "app/table2.h"

#include <cmath>
#include <cstdio>

namespace breathcam::app {

namespace {
std::string pm(const std::optional<double>& v, const std::optional<double>& sd, const char* f) {
  if (!v) return "n/a";
  char a[40], b[40];
  std::snprintf(a, sizeof a, f, *v);
  if (!sd) return a;  // a rate from the spectrum has no SD
  std::snprintf(b, sizeof b, f, *sd);
  return std::string(a) + " ± " + b;
}

}  // namespace

std::string num(const char* f, double v) {
  char a[40];
  std::snprintf(a, sizeof a, f, v);
  return a;
}

void Rmsd::add(double ref_vt, double ref_rr, double ref_it, const std::optional<double>& vt,
               const std::optional<double>& rr, const std::optional<double>& it) {
  if (rr) this->rr += (*rr - ref_rr) * (*rr - ref_rr), ++n_rr;
  if (it) this->it += (*it - ref_it) * (*it - ref_it), ++n_it;
  if (vt) {
    const double e = *vt - ref_vt;
    this->vt += e * e, ++n_vt;
    if (std::abs(e) > std::abs(worst_vt)) worst_vt = e;
  }
}

std::optional<double> Rmsd::get(double s, int n) const {
  return n ? std::optional<double>(std::sqrt(s / n)) : std::nullopt;
}

void print_table(const std::string& method, const std::vector<Row>& rows, Rmsd& ours, Rmsd& paper) {
  std::printf(
      "\n%s — Vt (mL), RR (/min), IT (s): reference | breathcam mean ± SD | paper's Table 2\n",
      method.c_str());
  std::printf("%-8s | %6s %17s %17s | %5s %15s %15s | %5s %15s %15s | %5s %6s %5s %4s\n", "session",
              "Vt", "breathcam", "paper", "RR", "breathcam", "paper", "IT", "breathcam", "paper",
              "Te", "I:E", "MV", "q");
  for (const Row& r : rows) {
    if (!r.reference) continue;
    const Reference& ref = *r.reference;
    std::string bv = "FAILED", br = "", bi = "", extra = "";
    if (r.result) {
      // breathcam's own Te, I:E, minute volume and quality (no reference has them)
      const BreathSummary& b = *r.result;
      extra =
          " | " + (b.te_s ? num("%5.2f", *b.te_s) : std::string("  n/a")) + " " +
          (b.ie_ratio && *b.ie_ratio > 0 ? num("1:%-4.1f", 1 / *b.ie_ratio)
                                         : std::string("   n/a")) +
          " " +
          (b.minute_volume_l_min ? num("%5.2f", *b.minute_volume_l_min) : std::string("  n/a")) +
          " " + num("%4.2f", b.quality);
      bv = pm(r.result->vt_ml, r.result->vt_sd_ml, "%.2f");
      br = pm(r.result->rr_bpm, r.result->rr_sd_bpm, "%.2f");
      bi = pm(r.result->it_s, r.result->it_sd_s, "%.3f");
      ours.add(ref.vt_ml, ref.rr_bpm, ref.it_s, r.result->vt_ml, r.result->rr_bpm, r.result->it_s);
    }
    std::string pv = "", pr = "", pi = "";
    if (r.paper) {
      pv = pm(r.paper->paper_vt_ml, r.paper->paper_vt_sd_ml, "%.2f");
      pr = pm(r.paper->paper_rr_bpm, r.paper->paper_rr_sd_bpm, "%.2f");
      pi = pm(r.paper->paper_it_s, r.paper->paper_it_sd_s, "%.3f");
      paper.add(ref.vt_ml, ref.rr_bpm, ref.it_s, r.paper->paper_vt_ml, r.paper->paper_rr_bpm,
                r.paper->paper_it_s);
    }
    std::printf("%-8s | %6.1f %17s %17s | %5.1f %15s %15s | %5.2f %15s %15s%s\n", r.name.c_str(),
                ref.vt_ml, bv.c_str(), pv.c_str(), ref.rr_bpm, br.c_str(), pr.c_str(), ref.it_s,
                bi.c_str(), pi.c_str(), extra.c_str());
    if (!r.result) std::printf("         | %s\n", r.error.c_str());
  }
  auto cell = [](const std::optional<double>& v, const char* f) {
    return v ? num(f, *v) : std::string("n/a");
  };
  std::printf("%-8s | %6s %17s %17s | %5s %15s %15s | %5s %15s %15s\n", "RMSD", "",
              cell(ours.get(ours.vt, ours.n_vt), "%.2f").c_str(),
              cell(paper.get(paper.vt, paper.n_vt), "%.2f").c_str(), "",
              cell(ours.get(ours.rr, ours.n_rr), "%.2f").c_str(),
              cell(paper.get(paper.rr, paper.n_rr), "%.2f").c_str(), "",
              cell(ours.get(ours.it, ours.n_it), "%.3f").c_str(),
              cell(paper.get(paper.it, paper.n_it), "%.3f").c_str());
  std::printf("%-8s | %6s %17s %17s |\n", "worst", "", num("%+.2f", ours.worst_vt).c_str(),
              paper.n_vt ? num("%+.2f", paper.worst_vt).c_str() : "");
}

}  // namespace breathcam::app
