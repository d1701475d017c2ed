// Ensembles of runs against each other: the mean of an ensemble, a member's errors
// against a mean, and one ensemble's bias against another's spread.
#include <algorithm>
#include <cmath>

#include "app/accuracy/accuracy.h"

namespace decm::app::accuracy {

namespace {

// ys at x, linear between the xs; NaN outside them.
double interpolate_at(const std::vector<double>& xs, const std::vector<double>& ys, double x) {
  if (xs.empty()) return kNaN;
  if (x <= xs.front()) return x == xs.front() ? ys.front() : kNaN;
  for (std::size_t k = 1; k < xs.size(); ++k)
    if (x <= xs[k]) {
      const double t = (x - xs[k - 1]) / (xs[k] - xs[k - 1]);
      return ys[k - 1] + t * (ys[k] - ys[k - 1]);
    }
  return std::abs(x - xs.back()) < 1e-6 * std::max(1.0, x) ? ys.back() : kNaN;
}

}  // namespace

Mean mean_of(const std::vector<const Member*>& ms) {
  Mean a;
  a.conv = ms.front()->conv;
  double last = a.conv.back();
  std::size_t ncol = ms.front()->profile.size();
  for (const auto* m : ms) last = std::min(last, m->conv.back()), ncol = std::min(ncol, m->profile.size());
  while (!a.conv.empty() && a.conv.back() > last + 1e-6) a.conv.pop_back();
  a.height.assign(a.conv.size(), 0.0);
  a.ans.assign(a.conv.size(), 0.0);
  a.profile.assign(ncol, 0.0);
  const double w = 1.0 / double(ms.size());
  for (const auto* m : ms) {
    for (std::size_t k = 0; k < a.conv.size(); ++k) {
      a.height[k] += w * interpolate_at(m->conv, m->height, a.conv[k]);
      a.ans[k] += w * interpolate_at(m->conv, m->ans, a.conv[k]);
    }
    for (std::size_t c = 0; c < ncol; ++c) a.profile[c] += w * m->profile[c];
    a.slope_deg += w * m->slope_deg;
    a.h0 += w * m->h0;
  }
  return a;
}

Errors errors_of(const Member& m, const Mean& a) {
  auto rel = [&](const std::vector<double>& ys, const std::vector<double>& ref) {
    double d2 = 0, r2 = 0;
    int cnt = 0;
    for (std::size_t k = 0; k < a.conv.size(); ++k) {
      const double y = interpolate_at(m.conv, ys, a.conv[k]);
      if (!std::isfinite(y)) continue;
      d2 += (y - ref[k]) * (y - ref[k]), r2 += ref[k] * ref[k], ++cnt;
    }
    return cnt > 0 && r2 > 0 ? std::sqrt(d2 / r2) : kNaN;
  };
  Errors e;
  e.height = rel(m.height, a.height);
  e.ans = rel(m.ans, a.ans);
  double p2 = 0;
  const std::size_t nc = std::min(m.profile.size(), a.profile.size());
  for (std::size_t c = 0; c < nc; ++c) p2 += (m.profile[c] - a.profile[c]) * (m.profile[c] - a.profile[c]);
  e.profile = nc > 0 ? std::sqrt(p2 / double(nc)) / a.h0 : kNaN;
  e.slope = std::abs(m.slope_deg - a.slope_deg);
  return e;
}

Member as_member(const Mean& a) {
  Member m;
  m.conv = a.conv, m.height = a.height, m.ans = a.ans;
  m.profile = a.profile, m.slope_deg = a.slope_deg;
  return m;
}

Errors rms(const std::vector<Errors>& es) {
  Errors s{0, 0, 0, 0};
  for (const auto& e : es)
    s.height += e.height * e.height, s.ans += e.ans * e.ans, s.profile += e.profile * e.profile,
        s.slope += e.slope * e.slope;
  const double n = double(es.size());
  return es.empty()
             ? Errors{}
             : Errors{std::sqrt(s.height / n), std::sqrt(s.ans / n), std::sqrt(s.profile / n), std::sqrt(s.slope / n)};
}

Errors sd_of(const std::vector<Errors>& dev) {
  const double n = double(dev.size()), f = n > 1 ? std::sqrt(n / (n - 1)) : kNaN;
  const Errors r = rms(dev);
  return Errors{r.height * f, r.ans * f, r.profile * f, r.slope * f};
}

// A member's deviation from its own ensemble's mean is on average smaller, by
// sqrt((N-1)/N), than an independent member's, and an independent member's distance from
// an N-member mean is larger, by sqrt((N+1)/N), than the member spread: the spread a
// setting's error is held against is the reference members' RMS deviation times
// sqrt((N+1)/(N-1)).
Errors spread_of(const std::vector<Errors>& dev) {
  const double n = double(dev.size()), f = n > 1 ? std::sqrt((n + 1) / (n - 1)) : kNaN;
  const Errors r = rms(dev);
  return Errors{r.height * f, r.ans * f, r.profile * f, r.slope * f};
}

Comparison compare(const std::vector<const Member*>& own, const std::vector<const Member*>& other) {
  Comparison c;
  if (own.empty() || other.size() < 2) return c;
  const auto sd_about = [](const std::vector<const Member*>& ms, const Mean& mean) {
    std::vector<Errors> dev;
    for (const auto* m : ms) dev.push_back(errors_of(*m, mean));
    const Errors r = rms(dev);
    const double n = double(ms.size()), f = n > 1 ? std::sqrt(n / (n - 1)) : kNaN;
    return Errors{r.height * f, r.ans * f, r.profile * f, r.slope * f};
  };
  const Mean other_mean = mean_of(other), own_mean = mean_of(own);
  c.bias = errors_of(as_member(own_mean), other_mean);
  c.sd = sd_about(other, other_mean);
  const Errors own_sd = own.size() > 1 ? sd_about(own, own_mean) : Errors{};
  const double no = double(own.size()), nr = double(other.size());
  const auto nz = [&](double u, double v) { return std::sqrt(u * u / no + v * v / nr); };
  c.noise = Errors{nz(own_sd.height, c.sd.height), nz(own_sd.ans, c.sd.ans), nz(own_sd.profile, c.sd.profile),
                   nz(own_sd.slope, c.sd.slope)};
  const Scalar m2o = scalar_of(own, [](const Member& m) { return m.mode2_fraction; });
  const Scalar m2r = scalar_of(other, [](const Member& m) { return m.mode2_fraction; });
  c.mode2_bias = std::abs(m2o.mean - m2r.mean);
  c.mode2_sd = m2r.sd;
  c.mode2_noise = std::sqrt((std::isfinite(m2o.sd) ? m2o.sd * m2o.sd / m2o.n : 0.0) + m2r.sd * m2r.sd / m2r.n);
  c.within = c.bias.height <= c.sd.height && c.bias.ans <= c.sd.ans && c.bias.profile <= c.sd.profile &&
             c.bias.slope <= c.sd.slope && !(c.mode2_bias > c.mode2_sd);
  return c;
}

}  // namespace decm::app::accuracy
