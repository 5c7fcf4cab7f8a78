#pragma once
/// board.json (spec §2).
#include <string>

#include "io/types.h"

namespace breathcam {

/// Reads and validates a board file; throws Error naming the file and field.
Board read_board(const std::string& path);
/// Writes a board file atomically.
void write_board(const std::string& path, const Board& board);

}  // namespace breathcam
