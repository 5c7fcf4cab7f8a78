#pragma once
/// Finds the thoraco-abdominal region by itself: the part of the scene above
/// the mattress that moves with the breathing.
#include <string>

#include "io/frame_source.h"
#include "io/types.h"

namespace breathcam {

struct AutoRoiOptions {
  double seconds = 20;          ///< of the recording examined (from its start)
  double cell_m = 0.01;         ///< coarse grid of the motion analysis
  double fine_cell_m = 0.0025;  ///< drawn at this, averaged into the coarse cells (less noise)
  double search_half_m =
      0.6;  ///< search within this of the world origin (the board lay on the bed)
  double min_height_m = 0.01;  ///< above the mattress: on the body
  double band_low_s = 4.0;     ///< slower than this is drift, not breathing
  double band_high_s = 0.2;    ///< faster than this is noise
  /// t-statistic a region's summed motion with the breathing (at any phase:
  /// in step, lagging, or against it; as the one-sided t of the same
  /// false-alarm chance) needs to count as breathing.
  double min_t = 6.0;
  /// A cell, or a strip of cells along a side of the region's box, joins at
  /// this t: the torso is one surface, and its weakly moving parts (the ends
  /// of a small breath's torso) show summed long before they do cell by cell.
  double grow_t = 3.0;
  double margin_m = 0.03;  ///< added around the moving region
};

struct AutoRoi {
  Roi roi;
  int moving_cells = 0;
  double seconds_used = 0;
};

/// Reads frames of `source` (up to options.seconds), then returns the box
/// around the connected regions that move with the overall breathing signal
/// (at any phase: a paradoxical chest, a lagging abdomen): 4-connected cells
/// at t > grow_t whose summed motion has t > min_t, the box then grown by
/// strips of body cells at t > grow_t.
/// Throws Error when nothing above the mattress moves.
AutoRoi find_breathing_roi(FrameSource& source, const Rig& rig, const AutoRoiOptions& options = {});

}  // namespace breathcam
