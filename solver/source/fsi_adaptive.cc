// Error-controlled time steps (Time/Adaptive): the step taken, judged by the error control
// (StepErrorControl: against the history, or by step doubling where the trajectory has
// too few levels), accepted or retried, and where a step ends (output times, End time, the
// time the failure front reaches a cell centre).
#include "fsi_internal.h"

namespace aortic
{
  template <int dim>
  double
  FSIProblem<dim>::adaptive_step_end(const double t, const double step, const RunState &state) const
  {
    const auto  &tp = prm.time;
    const double h  = std::clamp(step, tp.minimum_time_step, tp.maximum_time_step);
    // The next time a step must end on: End time, or an output time whose snapshot is due.
    double event = tp.end_time;
    for (unsigned int k = 0; k < prm.output.output_times.size(); ++k)
      if (prm.output.write_snapshots && !state.written[k] &&
          prm.output.output_times[k] > t + snapshot_tolerance())
        event = std::min(event, prm.output.output_times[k]);
    double t_end = t + h;
    if (event - t <= h * (1. + 1e-9))
      t_end = event;
    else if (event - t < 2. * h)
      t_end = t + 0.5 * (event - t); // two even steps rather than a sliver before the event
    // The first conversion on the way: the step ends when the front reaches that centre.
    // One less than Minimum time step beyond a step's end (not an event's) ends it too:
    // the next step could not stop short of it, and its cell would convert late (measured:
    // 8 us after the front's arrival at a floor of 10 us, where a retried converting step
    // had stopped 2 us short).
    const double reach      = t_end == event ? t_end : t_end + tp.minimum_time_step;
    const double conversion = cell_states.first_conversion_time(triangulation, t, reach);
    if (conversion < reach)
      t_end = conversion;
    return std::max(t_end, std::min(event, t + tp.minimum_time_step));
  }

  template <int dim>
  NewtonInfo
  FSIProblem<dim>::advance_adaptive(RunState &state, StepRecord &record)
  {
    const auto &tp = prm.time;
    // What a rejected or failed attempt restores: both levels (with the Windkessel
    // pressures), the predictor's step, the
    // cell states (conversion is evaluated again at the retry's end time).
    const StateVector  start_solution = solution, start_old = old_solution;
    const double         start_last_step = last_step_size;
    const bool           start_converted = converted_since_step;
    const auto start_windkessel = outlets.levels;
    const std::uint64_t  start_implicit  = state.implicit_steps;
    CellStates<dim>      start_cells;
    if (cell_states.has_failure_zones())
      start_cells = cell_states;
    auto restore = [&] {
      solution             = start_solution;
      state.implicit_steps = start_implicit;
      old_solution         = start_old;
      last_step_size       = start_last_step;
      converted_since_step = start_converted;
      outlets.levels       = start_windkessel;
      if (cell_states.has_failure_zones())
        cell_states = start_cells;
      jacobian_is_current = false;
    };
    state.t_good = state.t;
    NewtonInfo info;
    while (true)
      {
        const double t_old = state.t, t = adaptive_step_end(t_old, state.next_step, state);
        const double h     = t - t_old;
        try
          {
            // A conversion changes a cell's equations at once, a jump that a theta near 1/2
            // leaves ringing in the stiff modes (their factor -(1 - theta) / theta, about -1
            // at small steps) and that no smaller step resolves: the step of the conversion
            // and the one after it are backward Euler steps, which damp them (Rannacher's
            // start-up of Crank-Nicolson after non-smooth data), and the error control's
            // history starts again after it.
            const bool converts = cell_states.has_failure_zones() && convert_failed_cells(t) > 0;
            if (converts)
              state.implicit_steps = 2;
            const double theta_step = state.implicit_steps > 0 ? 1. : tp.theta_for(h);
            // Every step is judged, at the order of its scheme. After a conversion the
            // trajectory starts again, at the start of the converting step (indicator) or at
            // its end (criterion). Where it has the levels the scheme's estimate needs (one
            // before the old level for backward Euler, two for the theta schemes:
            // local_error), the step is judged by them; where it has fewer (the run's first
            // two steps, the converting step of an indicator, the first step after a
            // criterion's conversion), by step doubling: the step is taken whole and again
            // as two halves from the same start, the halves' result kept, its error from
            // their difference (doubling_error), and its three levels start the history.
            const bool from_history = !converts && error_control.has_history(theta_step);
            const auto take = [&](const double from, const double to, const double th) {
              const NewtonInfo sub = do_time_step(from, to, th, state.largest_step_residual);
              state.largest_step_residual =
                std::max(state.largest_step_residual, sub.initial_residual);
              info.iterations += sub.iterations;
              info.jacobian_builds += sub.jacobian_builds;
              info.linear_iterations += sub.linear_iterations;
              info.final_residual = sub.final_residual;
            };
            double      error;
            StateVector history_start; // doubled: the step's start, the history's first level
            if (from_history)
              {
                take(t_old, t, theta_step);
                error = error_control.local_error(solution, old_solution, h, theta);
              }
            else
              {
                // The start as the conversion left it (its cells' pressures started).
                const StateVector start      = solution;
                const bool        start_flag = converted_since_step;
                take(t_old, t, theta_step);
                const StateVector whole = solution;
                solution             = start;
                old_solution         = start_old;
                last_step_size       = start_last_step;
                converted_since_step = start_flag;
                outlets.levels       = start_windkessel;
                const double t_half     = t_old + 0.5 * h;
                const double theta_half = state.implicit_steps > 0 ? 1. : tp.theta_for(0.5 * h);
                take(t_old, t_half, theta_half);
                take(t_half, t, theta_half);
                error = error_control.doubling_error(solution, whole, theta_step);
                history_start = start;
              }
            const double growth = error_control.growth(error, theta_step, from_history);
            // At the floor: the step asked for is Minimum time step (the step may be a
            // little longer, stretched to a conversion), and no smaller one is tried.
            const bool at_floor =
              std::min(h, state.next_step) <= tp.minimum_time_step * (1. + 1e-9);
            if (error <= 1. || at_floor)
              {
                // Failure computed from the solution at t: more cells than the limit, the
                // step again, smaller, so that the event is resolved in time.
                bool                            repeat  = false;
                const std::vector<std::uint64_t> failing = admitted_failures(t, h, repeat);
                if (repeat)
                  {
                    restore();
                    ++record.cuts;
                    state.next_step = h * tp.step_cut_factor;
                    continue;
                  }
                // Accepted (at the floor even above the tolerance: the table shows its error).
                // From the history: the old level joins it. Doubled: the start, the half
                // and the end are the trajectory's first three levels (before a conversion
                // at the start, none count).
                if (from_history)
                  error_control.remember(old_solution, h);
                else // old_solution: the halves' middle level
                  error_control.start_from_halves(history_start, old_solution, h);
                if (error > 1.)
                  {
                    ++state.floor_steps_above_tolerance;
                    if (state.floor_steps_above_tolerance <= 3)
                      std::cout << "Note: the step to t = " << t
                                << " s is accepted at Time/Minimum time step = "
                                << tp.minimum_time_step << " s with an error estimate of " << error
                                << " times the tolerance"
                                << (state.floor_steps_above_tolerance == 3 ?
                                      " (further ones are not said; the table's "
                                      "error_estimate column has every step's)" :
                                      "")
                                << std::endl;
                  }
                if (state.implicit_steps > 0)
                  --state.implicit_steps;
                if (!failing.empty())
                  {
                    // The cells convert at t: the next two steps are backward Euler steps
                    // (as after an indicator's conversion), and the trajectory starts at t.
                    convert_cells(failing, t);
                    error_control.forget();
                    state.implicit_steps        = 2;
                  }
                state.t        = t;
                state.next_step =
                  std::clamp(h * growth, tp.minimum_time_step, tp.maximum_time_step);
                record.size  = h;
                record.error = error;
                return info;
              }
            restore();
            ++record.rejected;
            state.next_step = std::max(h * std::min(growth, tp.safety_factor), tp.minimum_time_step);
            if (prm.output.verbose)
              std::cout << "  step to t = " << t << " s rejected: error estimate " << error
                        << "; retrying with dt = " << state.next_step << " s" << std::endl;
          }
        catch (const NewtonFailure &e)
          {
            restore();
            const double h_new = h * tp.step_cut_factor;
            if (h_new < tp.minimum_time_step)
              {
                std::ostringstream msg;
                msg << e.what() << " [after " << record.cuts
                    << " time-step cut(s) in the step from t = " << t_old
                    << " s; a further cut to dt = " << h_new
                    << " s would go below Time/Minimum time step = " << tp.minimum_time_step
                    << " s]";
                if (!e.inversion.empty())
                  throw MeshInversion(msg.str());
                if (dynamic_cast<const NonFiniteState *>(&e))
                  throw NonFiniteState(msg.str());
                throw NewtonFailure(msg.str());
              }
            ++record.cuts;
            state.next_step = h_new;
            std::cout << "Time-step cut: Newton failed in the step from t = " << t_old
                      << " s to t = " << t << " s; retrying with dt = " << h_new << " s"
                      << std::endl;
          }
        catch (const std::exception &)
          {
            restore(); // anything else (mesh inversion): the caller keeps the last state
            throw;
          }
      }
  }

  template double FSIProblem<2>::adaptive_step_end(double, double, const RunState &) const;
  template NewtonInfo FSIProblem<2>::advance_adaptive(RunState &, StepRecord &);
  template double FSIProblem<3>::adaptive_step_end(double, double, const RunState &) const;
  template NewtonInfo FSIProblem<3>::advance_adaptive(RunState &, StepRecord &);
} // namespace aortic
