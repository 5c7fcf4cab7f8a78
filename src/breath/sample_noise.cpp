#include "breath/sample_noise.h"

#include <cmath>

#include "io/detail/median.h"

namespace breathcam {

double sample_noise_sigma(const std::vector<VolumeSample>& curve) {
  std::vector<double> d2;
  for (size_t i = 1; i + 1 < curve.size(); ++i) {
    const double span = curve[i + 1].t_s - curve[i - 1].t_s;
    const double a = (curve[i + 1].t_s - curve[i].t_s) / span, b = 1 - a;
    const double e = curve[i].volume_ml - a * curve[i - 1].volume_ml - b * curve[i + 1].volume_ml;
    d2.push_back(std::abs(e) / std::sqrt(1 + a * a + b * b));
  }
  return detail::median(d2) / 0.6745;
}

}  // namespace breathcam
