#include "surface/threads.h"

#include <omp.h>

#include <algorithm>

namespace breathcam {

void set_surface_threads_for_this_thread(int threads) {
  omp_set_num_threads(threads > 0 ? threads : omp_get_num_procs());
}

}  // namespace breathcam
