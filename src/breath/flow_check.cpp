#include "breath/detail/flow_check.h"

#include <algorithm>
#include <cmath>

#include "breath/detail/format.h"
#include "breath/detail/mean_sd.h"

namespace breathcam::detail {

std::optional<std::string> unsettled_flow_warning(const std::vector<FittedBreath>& fits,
                                                  double min_weight) {
  std::vector<double> vt, it, other_vt, other_it, weight;
  bool sinusoidal = false;
  for (const FittedBreath& f : fits) {
    if (!f.ok || !std::isfinite(f.other_flow_vt_ml) || !std::isfinite(f.other_flow_it_s)) continue;
    vt.push_back(0.5 * (f.insp_ml + f.exp_ml)), it.push_back(f.t_peak_s - f.t_start_s);
    other_vt.push_back(f.other_flow_vt_ml), other_it.push_back(f.other_flow_it_s);
    weight.push_back(f.other_flow_weight);
    sinusoidal = sinusoidal || f.other_flow_sinusoidal;
  }
  if (vt.size() < 3) return std::nullopt;
  const MeanSd v = mean_sd(vt), ov = mean_sd(other_vt);
  const double se = *v.sd / std::sqrt(static_cast<double>(vt.size()));
  if (*mean_sd(weight).mean < min_weight || std::abs(*ov.mean - *v.mean) <= 2 * se)
    return std::nullopt;
  return std::string("Vt and IT depend on the inspiratory flow, which the curve does not ") +
         "settle: fitted with " +
         (sinusoidal ? "a sinusoidal" : "a ventilator's (constant or decelerating)") +
         fmt(" flow, the same breaths give Vt %.1f mL and IT %.2f s", *ov.mean,
             *mean_sd(other_it).mean) +
         fmt(" against %.1f mL and %.2f s as fitted; set --inspiratory-flow if it is known",
             *v.mean, *mean_sd(it).mean);
}

}  // namespace breathcam::detail
