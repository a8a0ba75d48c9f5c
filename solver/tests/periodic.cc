// The periodic summary of the transient Turek-Hron benchmarks (aortic/periodic.h) on signals
// whose mean, amplitude and frequency are known: a sine that grows into its periodic state
// (as FSI2/FSI3 do after the inflow ramp), the same with a wiggle at the mid-range, a signal
// with a second harmonic (the shape of the drag in FSI2), alone and summarised with the lift
// over the lift's period, and signals with no or too few periods in the window.
#include "common.h"

#include <aortic/periodic.h>

#include <cmath>

namespace
{
  // Samples of q on [0, t_end] with step dt [s].
  template <typename F>
  void
  sample(const double t_end, const double dt, F q, std::vector<double> &t, std::vector<double> &v)
  {
    t.clear(), v.clear();
    for (unsigned int k = 0; k * dt <= t_end + 1e-12; ++k)
      t.push_back(k * dt), v.push_back(q(k * dt));
  }

  bool
  close(const double a, const double b, const double rel)
  {
    return std::abs(a - b) <= rel * std::abs(b);
  }
} // namespace

int
main()
{
  const double pi = M_PI;
  std::vector<double> t, q;
  // Lift-like: mean 2.2, amplitude 150, 5.3 Hz, growing with a time constant of 0.5 s;
  // sampled with dt = 1e-3 s (FSI3's), 10 s long: the last third is saturated to 1e-3.
  const double m = 2.2, A = 150., f = 5.3;
  sample(
    10., 1e-3,
    [&](double s) { return m + A * (1 - std::exp(-s / 0.5)) * std::sin(2 * pi * f * s); }, t, q);
  auto p = aortic::periodic_summary(t, q);
  std::cout << "  growing sine: mean " << p.mean << ", amplitude " << p.amplitude << ", frequency "
            << p.frequency << " Hz, " << p.periods << " periods" << std::endl;
  CHECK(p.periods >= 16 && p.periods <= 18, "17 complete periods of 5.3 Hz in the last 3.33 s");
  CHECK(close(p.frequency, f, 1e-4), "frequency to 0.01 %");
  // The extremes are sampled: the sampled peak of a sine with 189 samples per period is low by
  // at most (2 pi f dt)^2 / 8 relative, 1.4e-4.
  CHECK(close(p.amplitude, A, 3e-4), "amplitude to 0.03 %");
  CHECK(std::abs(p.mean - m) <= 3e-4 * A, "mean to 0.03 % of the amplitude");

  // A wiggle of 2 % of the amplitude at 200 Hz must not add crossings.
  sample(
    10., 1e-3,
    [&](double s) {
      return m + A * std::sin(2 * pi * f * s) + 0.02 * A * std::sin(2 * pi * 200 * s);
    },
    t, q);
  p = aortic::periodic_summary(t, q);
  CHECK(close(p.frequency, f, 1e-3), "a wiggle at the mid-range leaves the frequency alone");

  // Drag-like (FSI2): mean 208.83, a dominant 3.8 Hz component of amplitude 70 and a 1.9 Hz
  // one of 10: each long period holds two humps of different height; both cross the
  // mid-range, so the dominant frequency is found, and the last period's extremes are
  // within the 1.9 Hz modulation of the amplitude.
  sample(
    15., 2e-3,
    [&](double s) {
      return 208.83 + 70 * std::sin(2 * pi * 3.8 * s) + 10 * std::sin(2 * pi * 1.9 * s);
    },
    t, q);
  p = aortic::periodic_summary(t, q);
  std::cout << "  two harmonics: mean " << p.mean << ", amplitude " << p.amplitude
            << ", frequency " << p.frequency << " Hz" << std::endl;
  CHECK(close(p.frequency, 3.8, 1e-3), "the dominant frequency of a signal with two harmonics");
  CHECK(std::abs(p.amplitude - 70) <= 10 && std::abs(p.mean - 208.83) <= 10,
        "its amplitude and mean within the subharmonic's amplitude");

  // The same drag with the lift beside it (1.9 Hz, amplitude 230): summarised together, the
  // drag's mean and amplitude come from the lift's last period, which holds both humps. The
  // exact extremes of 70 sin(2 pi 3.8 s) + 10 sin(2 pi 1.9 s) over a 1.9 Hz period, found
  // on a grid 100 times finer than the samples, are what they must match.
  {
    std::vector<double> drag, lift;
    sample(
      15., 2e-3,
      [&](double s) {
        return 208.83 + 70 * std::sin(2 * pi * 3.8 * s) + 10 * std::sin(2 * pi * 1.9 * s);
      },
      t, drag);
    sample(15., 2e-3, [&](double s) { return 230 * std::sin(2 * pi * 1.9 * s + 0.3); }, t, lift);
    double lo = INFINITY, hi = -INFINITY;
    for (unsigned int k = 0; k < 100000; ++k)
      {
        const double s = k / 1.9 / 100000;
        const double v = 70 * std::sin(2 * pi * 3.8 * s) + 10 * std::sin(2 * pi * 1.9 * s);
        lo = std::min(lo, v), hi = std::max(hi, v);
      }
    const auto both = aortic::periodic_summaries(t, {drag, lift});
    std::cout << "  drag beside the lift: mean " << both[0].mean << ", amplitude "
              << both[0].amplitude << " (exact " << 0.5 * (hi - lo) << "), frequency "
              << both[0].frequency << " Hz" << std::endl;
    CHECK(close(both[0].amplitude, 0.5 * (hi - lo), 1e-3), "the drag's amplitude over both humps");
    CHECK(std::abs(both[0].mean - (208.83 + 0.5 * (hi + lo))) <= 1e-3 * 70,
          "the drag's mean over both humps");
    CHECK(close(both[0].frequency, 3.8, 1e-3), "the drag keeps its own, dominant frequency");
    CHECK(close(both[1].amplitude, 230, 1e-3) && close(both[1].frequency, 1.9, 1e-3),
          "the lift's summary is its own");
  }

  // A constant signal and a run too short for two crossings in the window: no summary.
  sample(10., 1e-3, [](double) { return 1.; }, t, q);
  p = aortic::periodic_summary(t, q);
  CHECK(p.periods == 0 && std::isnan(p.frequency), "a constant signal has no period");
  sample(1., 1e-3, [&](double s) { return std::sin(2 * pi * 1.1 * s); }, t, q);
  CHECK(std::isnan(aortic::periodic_summary(t, q).mean),
        "one third of a 1.1 Hz period is no period");
  return 0;
}
