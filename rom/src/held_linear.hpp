#pragma once
// Linear interpolation between the entries of a sorted table, held at its ends: how the ROM
// families blend their parameter sets between training Mach numbers (and the frequency-domain
// model its points between reduced frequencies).

#include <cstddef>
#include <vector>

namespace rom::detail {

/// `points` sorted by increasing key(point), not empty. Outside [key(front), key(back)] the end
/// entry; between two entries lo, hi: mix(lo, hi, w), w = (x - key(lo)) / (key(hi) - key(lo)).
template <typename T, typename Key, typename Mix>
T held_linear(const std::vector<T>& points, double x, Key key, Mix mix) {
  if (points.size() == 1 || x <= key(points.front())) return points.front();
  if (x >= key(points.back())) return points.back();
  std::size_t i = 1;
  while (key(points[i]) < x) ++i;
  const T& lo = points[i - 1];
  const T& hi = points[i];
  return mix(lo, hi, (x - key(lo)) / (key(hi) - key(lo)));
}

}  // namespace rom::detail
