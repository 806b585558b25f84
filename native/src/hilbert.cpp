#include "optimaltin/hilbert.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <random>

namespace optimaltin {

namespace {

// The frame of the remaining (lower) bits is one of four: swapped or not, reflected or not (the
// two commute). Each level reads a quadrant in the current frame, emits its digit and updates
// the frame. state = swapped | reflected << 1.
std::uint32_t hilbert_levels(std::uint32_t x, std::uint32_t y, int levels, std::uint32_t& state) {
  std::uint32_t d = 0, swapped = state & 1u, reflected = state >> 1;
  for (int i = levels - 1; i >= 0; --i) {
    std::uint32_t bx = (((swapped ? y : x) >> i) & 1u) ^ reflected;
    std::uint32_t by = (((swapped ? x : y) >> i) & 1u) ^ reflected;
    d = (d << 2) | ((3u * bx) ^ by);
    std::uint32_t turn = by ^ 1u;  // the lower quadrants rotate
    reflected ^= turn & bx;
    swapped ^= turn;
  }
  state = swapped | reflected << 1;
  return d;
}

// Four levels at a time: for each frame and each 4-bit x, 4-bit y, the 8 digit bits and the frame
// that follows.
struct NibbleTable {
  std::uint8_t digits[4][256], next[4][256];
  NibbleTable() {
    for (std::uint32_t s = 0; s < 4; ++s)
      for (std::uint32_t xy = 0; xy < 256; ++xy) {
        std::uint32_t state = s;
        digits[s][xy] = static_cast<std::uint8_t>(hilbert_levels(xy >> 4, xy & 15u, 4, state));
        next[s][xy] = static_cast<std::uint8_t>(state);
      }
  }
};
const NibbleTable kNibbles;

}  // namespace

std::uint32_t hilbert_index(std::uint32_t x, std::uint32_t y, int order) {
  std::uint32_t state = 0;
  if (order % 4 != 0) return hilbert_levels(x, y, order, state);
  std::uint32_t d = 0;
  for (int i = order - 4; i >= 0; i -= 4) {
    std::uint32_t xy = ((x >> i) & 15u) << 4 | ((y >> i) & 15u);
    d = (d << 8) | kNibbles.digits[state][xy];
    state = kNibbles.next[state][xy];
  }
  return d;
}

std::vector<std::uint32_t> hilbert_keys(const Point* points, std::size_t n, Progress* progress) {
  std::vector<std::uint32_t> keys(n);
  if (n == 0) return keys;
  double xmin = points[0].x, xmax = xmin, ymin = points[0].y, ymax = ymin;
  for (std::size_t i = 1; i < n; ++i) {
    xmin = std::min(xmin, points[i].x);
    xmax = std::max(xmax, points[i].x);
    ymin = std::min(ymin, points[i].y);
    ymax = std::max(ymax, points[i].y);
  }
  // Full resolution: clustered data puts thousands of points in one cell of a coarser grid.
  const double cells = 65535.0;
  const double extent = std::max(xmax - xmin, ymax - ymin);
  const double scale = extent > 0 ? cells / extent : 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    auto qx = static_cast<std::uint32_t>(std::min(cells, (points[i].x - xmin) * scale));
    auto qy = static_cast<std::uint32_t>(std::min(cells, (points[i].y - ymin) * scale));
    keys[i] = hilbert_index(qx, qy, kHilbertLevels);
    if (progress) progress->tick(0.0);  // polls for cancel only; the sort is a small stage
  }
  return keys;
}

std::vector<std::int32_t> hilbert_order(const Point* points, std::size_t n, Progress* progress) {
  std::vector<std::int32_t> order(n);
  if (n == 0) return order;
  const int levels = kHilbertLevels;
  // key (32 bits) | index (32 bits); the order is only a heuristic, so rounding is harmless.
  std::vector<std::uint32_t> hk = hilbert_keys(points, n, progress);
  std::vector<std::uint64_t> keys(n), tmp(n);
  for (std::size_t i = 0; i < n; ++i) keys[i] = (std::uint64_t(hk[i]) << 32) | std::uint64_t(i);
  // LSD radix sort on the 2 * levels key bits, 11 bits per pass; stable: ties keep input order.
  for (int shift = 32; shift < 32 + 2 * levels; shift += 11) {
    std::array<std::size_t, 2048> count{};
    for (auto k : keys) ++count[(k >> shift) & 2047];
    std::size_t sum = 0;
    for (auto& c : count) {
      std::size_t here = c;
      c = sum;
      sum += here;
    }
    for (auto k : keys) tmp[count[(k >> shift) & 2047]++] = k;
    keys.swap(tmp);
  }
  for (std::size_t i = 0; i < n; ++i) order[i] = static_cast<std::int32_t>(keys[i] & 0xffffffffu);
  return order;
}

std::vector<std::int32_t> brio_order(const Point* points, std::size_t n, Progress* progress) {
  std::vector<std::int32_t> order(n);
  for (std::size_t i = 0; i < n; ++i) order[i] = static_cast<std::int32_t>(i);
  std::mt19937_64 rng(0x5eed);
  for (std::size_t i = n; i > 1; --i) {  // Fisher-Yates with a fixed seed: reproducible order
    std::size_t j = static_cast<std::size_t>(rng() % i);
    std::swap(order[i - 1], order[j]);
  }
  std::vector<Point> round_points;
  std::size_t end = n;
  while (end > 0) {
    std::size_t begin = end > 64 ? end / 4 : 0;  // the last round holds 3/4 of the points
    round_points.resize(end - begin);
    for (std::size_t i = begin; i < end; ++i) round_points[i - begin] = points[order[i]];
    std::vector<std::int32_t> local = hilbert_order(round_points.data(), end - begin, progress);
    std::vector<std::int32_t> ids(order.begin() + begin, order.begin() + end);
    for (std::size_t i = 0; i < local.size(); ++i) order[begin + i] = ids[local[i]];
    end = begin;
  }
  return order;
}

}  // namespace optimaltin
