#include "calib/board_pattern.h"

#include <algorithm>
#include <cmath>

#include "calib/board_geometry.h"
#include "calib/charuco.h"

namespace breathcam {

namespace {

float lookup(const std::vector<uint8_t>& img, int w, int h, double fu, double fv) {
  if (fu < 0 || fv < 0 || fu >= w - 1 || fv >= h - 1) return 1.0f;
  const int u0 = static_cast<int>(fu), v0 = static_cast<int>(fv);
  const float a = static_cast<float>(fu - u0), b = static_cast<float>(fv - v0);
  const uint8_t* r0 = &img[static_cast<size_t>(v0) * w + u0];
  const uint8_t* r1 = r0 + w;
  return ((1 - a) * (1 - b) * r0[0] + a * (1 - b) * r0[1] + (1 - a) * b * r1[0] + a * b * r1[1]) *
         (1.0f / 255);
}

// Fraction of [a, b) inside squares of even index along an axis of square length L.
double even_fraction(double a, double b, double L) {
  double sum = 0;
  for (double x = a; x < b;) {
    const double k = std::floor(x / L + 1e-12);
    const double end = std::min(b, (k + 1) * L);
    if (static_cast<long>(k) % 2 == 0) sum += end - x;
    x = end;
  }
  return sum / (b - a);
}

}  // namespace

float BoardPattern::albedo(double bx, double by, double marker_scale) const {
  const float sq = lookup(squares, width, height, bx * px_per_m - 0.5, by * px_per_m - 0.5);
  const double mx = centre.x() + (bx - centre.x()) / marker_scale,
               my = centre.y() + (by - centre.y()) / marker_scale;
  const float mk = lookup(markers, width, height, mx * px_per_m - 0.5, my * px_per_m - 0.5);
  return std::min(sq, mk);
}

bool BoardPattern::near_marker(double bx, double by, double grow) const {
  const int i = static_cast<int>(std::floor(bx / square)),
            j = static_cast<int>(std::floor(by / square));
  for (int dj = -1; dj <= 1; ++dj)
    for (int di = -1; di <= 1; ++di) {
      const int a = i + di, b = j + dj;
      if (a < 0 || b < 0 || a >= squares_x || b >= squares_y) continue;
      if (((a + b) % 2 == 0) != even_white) continue;
      const double x0 = a * square + 0.5 * (square - marker),
                   y0 = b * square + 0.5 * (square - marker);
      if (bx > x0 - grow && bx < x0 + marker + grow && by > y0 - grow && by < y0 + marker + grow)
        return true;
    }
  return false;
}

BoardPattern make_board_pattern(const Board& board, double px_per_m) {
  BoardPattern p;
  p.px_per_m = px_per_m;
  const double L = board.square_length_m, M = board.marker_length_m;
  const double W = board.squares_x * L, H = board.squares_y * L;
  p.width = static_cast<int>(std::ceil(W * px_per_m));
  p.height = static_cast<int>(std::ceil(H * px_per_m));
  p.centre = {0.5 * W, 0.5 * H};
  // Which squares are black, and each marker's bits, read off OpenCV's own
  // drawing at cell centres (its layout and bit order, not its edge
  // positions: OpenCV places markers up to a drawing pixel off).
  const int cells = charuco_dictionary(board.dictionary)->markerSize + 2;
  const double cell = M / cells;
  const double draw_ppm = std::max(2000.0, 8 / cell);
  const BoardImage drawn = draw_board(board, draw_ppm);
  auto drawn_white = [&](double bx, double by) {
    const int u = std::clamp(static_cast<int>(bx * draw_ppm), 0, drawn.width - 1);
    const int v = std::clamp(static_cast<int>(by * draw_ppm), 0, drawn.height - 1);
    return drawn.pixels[static_cast<size_t>(v) * drawn.width + u] > 127;
  };
  const bool even_white = drawn_white(0.5 * L, 0.5 * L);
  p.square = L;
  p.marker = M;
  p.squares_x = board.squares_x;
  p.squares_y = board.squares_y;
  p.even_white = even_white;
  std::vector<std::vector<char>> bits;  // per square (row-major): cells × cells, 1 = white
  for (int j = 0; j < board.squares_y; ++j)
    for (int i = 0; i < board.squares_x; ++i) {
      std::vector<char> b;
      if (((i + j) % 2 == 0) == even_white) {
        const double x0 = i * L + 0.5 * (L - M), y0 = j * L + 0.5 * (L - M);
        for (int cy = 0; cy < cells; ++cy)
          for (int cx = 0; cx < cells; ++cx)
            b.push_back(drawn_white(x0 + (cx + 0.5) * cell, y0 + (cy + 0.5) * cell));
      }
      bits.push_back(std::move(b));
    }
  p.squares.resize(static_cast<size_t>(p.width) * p.height);
  p.markers.assign(p.squares.size(), 255);
  const double d = 1 / px_per_m;
  std::vector<double> ex(p.width), ey(p.height);
  for (int u = 0; u < p.width; ++u) ex[u] = even_fraction(u * d, (u + 1) * d, L);
  for (int v = 0; v < p.height; ++v) ey[v] = even_fraction(v * d, (v + 1) * d, L);
  constexpr int kSub = 4;  // sub-samples per raster pixel side for the markers' cells
  for (int v = 0; v < p.height; ++v)
    for (int u = 0; u < p.width; ++u) {
      // Area of the raster pixel in squares whose index sum is even.
      const double even = ex[u] * ey[v] + (1 - ex[u]) * (1 - ey[v]);
      const double white = even_white ? even : 1 - even;
      p.squares[static_cast<size_t>(v) * p.width + u] =
          static_cast<uint8_t>(std::lround(255 * white));
      int on = 0, n = 0;
      for (int sv = 0; sv < kSub; ++sv)
        for (int su = 0; su < kSub; ++su) {
          const double bx = (u + (su + 0.5) / kSub) * d, by = (v + (sv + 0.5) / kSub) * d;
          const int i = static_cast<int>(bx / L), j = static_cast<int>(by / L);
          ++n;
          if (i >= board.squares_x || j >= board.squares_y) {
            ++on;
            continue;
          }
          const auto& b = bits[static_cast<size_t>(j) * board.squares_x + i];
          const double mx = (bx - i * L - 0.5 * (L - M)) / cell,
                       my = (by - j * L - 0.5 * (L - M)) / cell;
          if (b.empty() || mx < 0 || my < 0 || mx >= cells || my >= cells) {
            ++on;
            continue;
          }
          on += b[static_cast<size_t>(my) * cells + static_cast<size_t>(mx)];
        }
      p.markers[static_cast<size_t>(v) * p.width + u] =
          static_cast<uint8_t>(std::lround(255.0 * on / n));
    }
  return p;
}

}  // namespace breathcam
