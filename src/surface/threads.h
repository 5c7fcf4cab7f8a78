#pragma once
/// How many threads the surface steps (Open3D's OpenMP loops) use when called
/// from the calling thread. Running several reconstructions in parallel, give
/// each worker 1 so that they do not oversubscribe the cores. 0: every core.
namespace breathcam {

void set_surface_threads_for_this_thread(int threads);

}  // namespace breathcam
