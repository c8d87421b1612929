#include "fem/contact.h"

namespace greenbody::fem {

double contact_radius(const std::vector<std::pair<double, double>>& s) {
  long last = -1;
  for (std::size_t i = 0; i < s.size(); ++i)
    if (s[i].second <= 0.0) last = static_cast<long>(i);
  if (last < 0) return 0.0;
  const auto& a = s[static_cast<std::size_t>(last)];
  if (static_cast<std::size_t>(last) + 1 >= s.size()) return a.first;
  const auto& b = s[static_cast<std::size_t>(last) + 1];
  const double t = (0.0 - a.second) / (b.second - a.second);
  return a.first + t * (b.first - a.first);
}

}  // namespace greenbody::fem
