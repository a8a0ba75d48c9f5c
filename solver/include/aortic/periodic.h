// Mean, amplitude and frequency of a sampled periodic signal, as the Turek & Hron (2006)
// benchmark reports its transient cases (CSM3, CFD3, FSI2, FSI3). Used by
// aortic_turek_hron_bench; header-only, so that a test can check it on signals with known
// answers.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <vector>

namespace aortic
{
  struct PeriodicSummary
  {
    double       mean      = NAN; // (max + min)/2 over the last period, unit of the signal
    double       amplitude = NAN; // (max - min)/2 over the last period, unit of the signal
    double       frequency = NAN; // 1/period [Hz] when t is in s
    unsigned int periods   = 0;   // complete periods in the analysed window
    double       last_start = NAN, last_end = NAN; // the last complete period [unit of t]
  };

  /**
   * Mean (max + min)/2 and amplitude (max - min)/2 of q from its samples with
   * t_start <= t < t_end, into @p p (NaNs where there are none).
   */
  inline void
  extremes_over(const std::vector<double> &t, const std::vector<double> &q, const double t_start,
                const double t_end, PeriodicSummary &p)
  {
    double a = INFINITY, b = -INFINITY;
    for (std::size_t i = 0; i < std::min(t.size(), q.size()); ++i)
      if (t[i] >= t_start && t[i] < t_end)
        a = std::min(a, q[i]), b = std::max(b, q[i]);
    p.mean      = a <= b ? 0.5 * (a + b) : NAN;
    p.amplitude = a <= b ? 0.5 * (b - a) : NAN;
  }

  /**
   * The periodic summary of q(t) (samples in increasing t). Only the last @p window_fraction
   * of the simulated time is looked at: before it lie the inflow ramp and the growth of the
   * oscillation. Periods are delimited by upward crossings of the window's mid-range, with
   * hysteresis: a crossing counts only after the signal has been below mid - 10 % of the half
   * range since the previous one, so that wiggles near the mid-range add no crossings. The
   * frequency comes from all complete periods of the window (crossing times interpolated
   * linearly between samples), mean and amplitude from the extremes of the last complete
   * period (for several signals of one run, see periodic_summaries below). Fewer than two
   * crossings (not periodic, or too short a run) give NaNs and periods = 0.
   */
  inline PeriodicSummary
  periodic_summary(const std::vector<double> &t, const std::vector<double> &q,
                   const double window_fraction = 1. / 3.)
  {
    PeriodicSummary   p;
    const std::size_t n = std::min(t.size(), q.size());
    if (n < 10)
      return p;
    const double t_window = t[n - 1] - window_fraction * (t[n - 1] - t[0]);
    std::size_t  first    = 0;
    while (first < n && t[first] < t_window)
      ++first;
    if (n - first < 10)
      return p;
    double lo = q[first], hi = q[first];
    for (std::size_t i = first; i < n; ++i)
      lo = std::min(lo, q[i]), hi = std::max(hi, q[i]);
    const double mid = 0.5 * (lo + hi), arm = mid - 0.1 * 0.5 * (hi - lo);
    std::vector<double>      crossings; // times of the upward crossings
    bool                     armed = q[first] < arm;
    for (std::size_t i = first + 1; i < n; ++i)
      {
        if (q[i] < arm)
          armed = true;
        if (armed && q[i - 1] < mid && q[i] >= mid)
          {
            crossings.push_back(t[i - 1] +
                                (mid - q[i - 1]) / (q[i] - q[i - 1]) * (t[i] - t[i - 1]));
            armed = false;
          }
      }
    if (crossings.size() < 2)
      return p;
    p.periods    = crossings.size() - 1;
    p.frequency  = p.periods / (crossings.back() - crossings.front());
    p.last_start = crossings[crossings.size() - 2];
    p.last_end   = crossings.back();
    extremes_over(t, q, p.last_start, p.last_end, p);
    return p;
  }

  /**
   * The periodic summaries of several signals of one run (each as periodic_summary gives
   * it), with every mean and amplitude taken from the extremes over one common period: the
   * last complete period of the slowest signal, the run's fundamental. A signal at twice
   * that frequency (the drag of FSI2 and FSI3: one hump per stroke of the bar, the two
   * strokes unequal since the cylinder sits off the channel's centre line) has two unequal
   * humps per fundamental period; its own last period holds one of them, which one depending
   * on where the run ends (FSI2 on level 1: 75.7 and 72.1 N/m in turn). Its frequency stays
   * its own, the dominant one, as the benchmark reports it.
   */
  inline std::vector<PeriodicSummary>
  periodic_summaries(const std::vector<double> &t, const std::vector<std::vector<double>> &signals,
                     const double window_fraction = 1. / 3.)
  {
    std::vector<PeriodicSummary> p;
    const PeriodicSummary       *slowest = nullptr;
    for (const auto &q : signals)
      p.push_back(periodic_summary(t, q, window_fraction));
    for (const auto &s : p)
      if (s.periods > 0 && (!slowest || s.frequency < slowest->frequency))
        slowest = &s;
    if (slowest)
      {
        const double t_start = slowest->last_start, t_end = slowest->last_end;
        for (std::size_t k = 0; k < p.size(); ++k)
          if (p[k].periods > 0)
            extremes_over(t, signals[k], t_start, t_end, p[k]);
      }
    return p;
  }
} // namespace aortic
