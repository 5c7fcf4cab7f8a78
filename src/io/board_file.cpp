#include "io/board_file.h"

#include "io/detail/json_formats.h"

namespace breathcam {
namespace detail {

Board board_from_json(const json& j, const std::string& file, const std::string& prefix) {
  Board b;
  b.type = get_string(j, "type", file, prefix);
  if (b.type != "charuco")
    fail(file,
         "field '" + prefix + "type' is \"" + b.type + "\"; only \"charuco\" boards are supported");
  b.squares_x = get_int(j, "squares_x", file, prefix);
  b.squares_y = get_int(j, "squares_y", file, prefix);
  b.square_length_m = get_number(j, "square_length_m", file, prefix);
  b.marker_length_m = get_number(j, "marker_length_m", file, prefix);
  b.dictionary = get_string(j, "dictionary", file, prefix);
  if (b.squares_x < 2 || b.squares_y < 2)
    fail(file, "fields '" + prefix + "squares_x/squares_y' must both be at least 2");
  if (!(b.square_length_m > 0))
    fail(file, "field '" + prefix + "square_length_m' must be positive");
  if (!(b.marker_length_m > 0 && b.marker_length_m < b.square_length_m))
    fail(file,
         "field '" + prefix + "marker_length_m' must be positive and smaller than square_length_m");
  static const char* known[] = {"DICT_4X4_50",        "DICT_4X4_100",        "DICT_4X4_250",
                                "DICT_4X4_1000",      "DICT_5X5_50",         "DICT_5X5_100",
                                "DICT_5X5_250",       "DICT_5X5_1000",       "DICT_6X6_50",
                                "DICT_6X6_100",       "DICT_6X6_250",        "DICT_6X6_1000",
                                "DICT_7X7_50",        "DICT_7X7_100",        "DICT_7X7_250",
                                "DICT_7X7_1000",      "DICT_ARUCO_ORIGINAL", "DICT_APRILTAG_16h5",
                                "DICT_APRILTAG_25h9", "DICT_APRILTAG_36h10", "DICT_APRILTAG_36h11"};
  bool ok = false;
  for (const char* k : known) ok = ok || b.dictionary == k;
  if (!ok)
    fail(file, "field '" + prefix + "dictionary' is \"" + b.dictionary +
                   "\", not an OpenCV predefined dictionary");
  return b;
}

json board_to_json(const Board& b) {
  return json{{"type", b.type},
              {"squares_x", b.squares_x},
              {"squares_y", b.squares_y},
              {"square_length_m", b.square_length_m},
              {"marker_length_m", b.marker_length_m},
              {"dictionary", b.dictionary}};
}

}  // namespace detail

Board read_board(const std::string& path) {
  return detail::board_from_json(detail::read_json_file(path), path);
}

void write_board(const std::string& path, const Board& board) {
  detail::write_json_file(path, detail::board_to_json(board));
}

}  // namespace breathcam
