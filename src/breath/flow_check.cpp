#include "breath/detail/flow_check.h"

#include <algorithm>
#include <cmath>

#include "breath/detail/format.h"

namespace breathcam::detail {

std::optional<std::string> unsettled_flow_warning(const std::vector<FittedBreath>& fits,
                                                  double min_weight) {
  double n = 0, vt = 0, vt2 = 0, it = 0, other_vt = 0, other_it = 0, weight = 0;
  bool sinusoidal = false;
  for (const FittedBreath& f : fits) {
    if (!f.ok || !std::isfinite(f.other_flow_vt_ml) || !std::isfinite(f.other_flow_it_s)) continue;
    const double v = 0.5 * (f.insp_ml + f.exp_ml);
    n += 1, vt += v, vt2 += v * v, it += f.t_peak_s - f.t_start_s;
    other_vt += f.other_flow_vt_ml, other_it += f.other_flow_it_s, weight += f.other_flow_weight;
    sinusoidal = sinusoidal || f.other_flow_sinusoidal;
  }
  if (n < 3) return std::nullopt;
  vt /= n, it /= n, other_vt /= n, other_it /= n, weight /= n;
  const double sd = std::sqrt(std::max(0.0, vt2 / n - vt * vt) * n / (n - 1));
  if (weight < min_weight || std::abs(other_vt - vt) <= 2 * sd / std::sqrt(n)) return std::nullopt;
  return std::string("Vt and IT depend on the inspiratory flow, which the curve does not ") +
         "settle: fitted with " +
         (sinusoidal ? "a sinusoidal" : "a ventilator's (constant or decelerating)") +
         fmt(" flow, the same breaths give Vt %.1f mL and IT %.2f s", other_vt, other_it) +
         fmt(" against %.1f mL and %.2f s as fitted; set --inspiratory-flow if it is known", vt,
             it);
}

}  // namespace breathcam::detail
