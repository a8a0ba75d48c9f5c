// The run: the steady solve, or the time loop of the theta scheme from its start (t = 0, a
// restart, another run's state), each step with rupture by cell conversion before it and
// time-step cuts where Newton fails, the per-step table, snapshots at the output times and
// checkpoints.
#include "fsi_internal.h"

#include <signal.h>

#include <csignal>
#include <cstdint>

namespace aortic
{
  namespace fs = std::filesystem;

  namespace
  {
    // SIGTERM (a cluster's time limit, `kill`) and SIGINT (Ctrl-C) ask the run to stop after
    // the step under way; a second one ends it at once (SA_RESETHAND: the default action).
    volatile std::sig_atomic_t stop_signal = 0;
    extern "C" void
    request_stop(const int signal)
    {
      stop_signal = signal;
    }
    // The handlers for the time loop, and the previous ones back when it ends.
    class StopRequests
    {
    public:
      StopRequests()
      {
        stop_signal = 0;
        struct sigaction action = {};
        action.sa_handler       = request_stop;
        action.sa_flags         = SA_RESETHAND;
        sigemptyset(&action.sa_mask);
        sigaction(SIGTERM, &action, &previous_term);
        sigaction(SIGINT, &action, &previous_int);
      }
      ~StopRequests()
      {
        sigaction(SIGTERM, &previous_term, nullptr);
        sigaction(SIGINT, &previous_int, nullptr);
      }
      /** The signal one of the processes received (0: none); collective. */
      static int
      received(const MPI_Comm communicator)
      {
        return Utilities::MPI::max(static_cast<int>(stop_signal), communicator);
      }

    private:
      struct sigaction previous_term = {}, previous_int = {};
    };

    // "1 h 02 min", "3 min 20 s", "12 s": a duration [s] as a person reads it.
    std::string
    format_duration(const double seconds)
    {
      const long s = std::lround(std::max(seconds, 0.));
      std::ostringstream out;
      if (s >= 3600)
        out << s / 3600 << " h " << std::setw(2) << std::setfill('0') << (s % 3600) / 60 << " min";
      else if (s >= 60)
        out << s / 60 << " min " << std::setw(2) << std::setfill('0') << s % 60 << " s";
      else
        out << s << " s";
      return out.str();
    }
  } // namespace

  // ------------------------------------------------------------------ rupture (branch)

  template <int dim>
  unsigned int
  FSIProblem<dim>::convert_failed_cells(const double t)
  {
    if (!cell_states.has_failure_zones())
      return 0; // a scene without failure zones pays nothing
    TimerOutput::Scope              timer_scope(timer, "rupture: conversion");
    const unsigned int              before    = cell_states.n_converted();
    const std::vector<unsigned int> converted = cell_states.convert(triangulation, t);
    const unsigned int              n         = cell_states.n_converted() - before;
    if (n == 0)
      return 0;
    started_conversion(converted, n, t, "indicator");
    return n;
  }

  template <int dim>
  typename FailureCriteria<dim>::Field
  FSIProblem<dim>::failure_field(const StateVector &state) const
  {
    return failure_criteria.evaluate(mapping, dof_handler, cell_states, prm.solid, state);
  }

  template <int dim>
  void
  FSIProblem<dim>::convert_cells(const std::vector<std::uint64_t> &cells, const double t)
  {
    if (cells.empty())
      return;
    TimerOutput::Scope timer_scope(timer, "rupture: conversion");
    started_conversion(cell_states.convert_cells(cells, t), cells.size(), t, "failure criterion");
  }

  template <int dim>
  void
  FSIProblem<dim>::started_conversion(const std::vector<unsigned int> &converted,
                                      const unsigned int n, const double t, const char *cause)
  {
    initialize_converted_pressure(mapping, dof_handler, cell_states, converted, prm.solid,
                                  solution);
    converted_since_step = true;
    // The converted cells obey other equations now: the Jacobian is no longer current.
    jacobian_is_current = false;
    have_factorization  = false;
    if (prm.output.verbose)
      std::cout << "  rupture: " << n << " cell(s) converted at t = " << t
                << " s by the " << cause << " (" << cell_states.n_converted() << " in all)"
                << std::endl;
  }

  template <int dim>
  std::vector<std::uint64_t>
  FSIProblem<dim>::admitted_failures(const double t, const double h, bool &repeat)
  {
    repeat = false;
    if (failure_criteria.empty())
      return {};
    const auto field = failure_field(solution);
    failure_criteria.accumulate_damage(cell_states, field, h);
    // the same list on every process (gathered from the cells' owners)
    std::vector<std::uint64_t> failing = failure_criteria.failing(triangulation, cell_states, field);
    const unsigned int        limit   = prm.rupture.max_conversions_per_step;
    if (failing.size() <= limit)
      return failing;
    if (h * prm.time.step_cut_factor >= prm.time.minimum_time_step * (1. - 1e-9))
      {
        std::cout << "Time-step cut: " << failing.size()
                  << " cells would fail by the failure criteria in the step to t = " << t
                  << " s, more than Rupture/Maximum conversions per step = " << limit
                  << "; retrying with dt = " << h * prm.time.step_cut_factor << " s" << std::endl;
        repeat = true;
        return {};
      }
    std::cout << "Rupture: " << failing.size() << " cells fail by the failure criteria at t = " << t
              << " s at Time/Minimum time step; the " << limit
              << " with the largest failure index convert now, the others wait" << std::endl;
    failing.resize(limit);
    return failing;
  }

  // ------------------------------------------------------------------ the run

  template <int dim>
  void
  FSIProblem<dim>::run()
  {
    fs::create_directories(prm.output.directory);
    const auto wall_start = std::chrono::steady_clock::now();
    auto       wall       = [&] {
      return std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
    };
    // The first process writes the table (a restart has its rows from the checkpoint).
    StepTable table(prm.output.directory, table_header(), is_root());
    RunState  state;
    state.written.assign(prm.output.output_times.size(), false);

    std::cout << "Mesh: " << triangulation.n_global_active_cells() << " cells, " << dof_handler.n_dofs()
              << " DoFs (Q" << fe.degree << "^" << dim << " x Q" << fe.degree << "^" << dim
              << " x P" << fe.degree - 1 << "disc)";
    if (n_ranks > 1)
      {
        // What each process holds of the refined mesh: its own cells and its ghosts, and
        // the whole coarse mesh (Mesh/Global refinements = 0: the mesh itself)
        unsigned int held = 0;
        for (const auto &cell : triangulation.active_cell_iterators())
          held += cell->is_artificial() ? 0 : 1;
        std::cout << " on " << n_ranks << " MPI processes, each holding its own cells and "
                  << "their ghosts (at most " << Utilities::MPI::max(held, mpi_communicator)
                  << ") beside the coarse mesh's " << triangulation.n_cells(0);
      }
    std::cout << std::endl;

    if (prm.time.steady)
      {
        table.remove_earlier();
        convert_failed_cells(prm.time.end_time); // phi at the steady time
        const double     t0   = wall();
        const NewtonInfo info = solve_steady();
        const auto       f    = compute_functionals(solution);
        table.append(table_row(time, info, f, wall() - t0, {}));
        table.finish();
        if (prm.output.write_snapshots)
          write_snapshot(solution, time, "solution-steady");
        std::cout << "Steady solve: " << info.load_steps << " load step(s), " << info.iterations << " Newton iterations, "
                  << info.jacobian_builds << " Jacobians, |R| = " << info.final_residual
                  << std::endl;
        return;
      }

    const double       dt      = prm.time.time_step;
    const unsigned int n_steps = prm.time.n_steps();
    const unsigned int first   = start_transient(state, table);
    table.remove_earlier();
    jacobian_is_current        = false;
    if (prm.time.adaptive && state.next_step <= 0.)
      state.next_step = dt; // Time step is the first step
    // Fixed steps end at step * dt; adaptive ones at End time.
    auto done = [&](const unsigned int step) {
      return prm.time.adaptive ? state.t >= prm.time.end_time * (1. - 1e-12) : step > n_steps;
    };
    // How far the run is, every Output/Progress interval of wall time whatever Verbose
    // says: a log that `tail -f` follows shows it moving, and when it will end.
    const double t_first = state.t;
    unsigned int steps_run = 0, newton_run = 0, cuts_run = 0;
    double       last_progress = wall();
    auto         progress      = [&](const unsigned int step) {
      const double elapsed = wall(), simulated = state.t - t_first;
      const double to_go   = simulated > 0. ?
                               (prm.time.end_time - state.t) * (elapsed / simulated) : 0.;
      std::ostringstream line;
      line << "Progress: t = " << std::setprecision(6) << state.t << " s of "
           << prm.time.end_time << " s (" << std::fixed << std::setprecision(1)
           << 100. * state.t / prm.time.end_time << " %), step " << step << ", "
           << std::setprecision(3) << elapsed / steps_run << " s per step, "
           << std::setprecision(1) << static_cast<double>(newton_run) / steps_run
           << " Newton iterations per step, " << cuts_run << " time-step cut(s), ETA "
           << format_duration(to_go);
      std::cout << line.str() << std::endl;
      last_progress = elapsed;
    };
    const StopRequests stop_requests;
    for (unsigned int step = first; !done(step); ++step)
      {
        const double t0 = wall();
        StepRecord   record;
        NewtonInfo   info;
        try
          {
            if (prm.time.adaptive)
              info = advance_adaptive(state, record);
            else
              {
                info    = advance((step - 1) * dt, step * dt, state, record.cuts);
                state.t = step * dt;
              }
          }
        catch (const std::exception &)
          {
            // Stop loudly with the last converged state and the table up to it. A state
            // that cannot be written (not finite) is said, and the first error stays the
            // one the run ends with.
            table.finish();
            try
              {
                write_snapshot(solution, state.t_good, "last_good");
              }
            catch (const std::exception &e)
              {
                std::cout << "Note: the last good state was not written: " << e.what()
                          << std::endl;
              }
            throw;
          }
        const double t_end = state.t;
        const auto   f     = compute_functionals(solution);
        table.append(table_row(t_end, info, f, wall() - t0, record));
        if (prm.output.verbose)
          std::cout << "  step " << step << " t = " << t_end << " s: " << info.iterations
                    << " Newton iterations"
                    << (record.cuts ? ", " + std::to_string(record.cuts) + " cut(s)" : "")
                    << std::endl;
        write_due_snapshot(t_end, step, state);
        state.step = step;
        ++steps_run;
        newton_run += info.iterations;
        cuts_run += record.cuts;
        const bool last = done(step + 1);
        if (!last && wall() - last_progress >= prm.output.progress_interval)
          progress(step);
        const bool may_restart = !parameter_fingerprint.empty();
        if (may_restart && prm.output.checkpoint_interval > 0 &&
            step % prm.output.checkpoint_interval == 0)
          write_checkpoint(state, table);
        // A stop asked for: the step is done; its checkpoint, and the table left as the
        // unfinished one (statistics.txt.tmp), which a restart continues.
        if (const int signal = last ? 0 : StopRequests::received(mpi_communicator))
          {
            if (may_restart && !(prm.output.checkpoint_interval > 0 &&
                                 step % prm.output.checkpoint_interval == 0))
              write_checkpoint(state, table);
            table.leave_unfinished();
            std::ostringstream msg;
            msg << "stopped by " << (signal == SIGINT ? "SIGINT" : "SIGTERM") << " after step "
                << step << " (t = " << std::setprecision(10) << state.t << " s of "
                << prm.time.end_time << " s); ";
            if (may_restart)
              msg << "its checkpoint is "
                  << (fs::path(prm.output.directory) / "checkpoint.bin").string()
                  << ": run again with --restart to go on";
            else
              msg << "no checkpoint (this program does not say which parameters it runs)";
            throw RunInterrupted(msg.str());
          }
      }
    if (steps_run > 0)
      progress(state.step);
    table.finish();
  }

  template <int dim>
  unsigned int
  FSIProblem<dim>::start_transient(RunState &state, StepTable &table)
  {
    // From rest: v = u = 0 with the Dirichlet data of t = 0, and the failure zones then.
    const double       dt      = prm.time.time_step;
    const unsigned int n_steps = prm.time.n_steps();
    solution                   = 0;
    solution.update_ghost_values();
    apply_dirichlet(solution, 0.);
    convert_failed_cells(0.);
    old_solution = solution;

    const fs::path checkpoint_path = fs::path(prm.output.directory) / "checkpoint.bin";
    if (restart && !parameter_fingerprint.empty() && fs::exists(checkpoint_path))
      {
        try
          {
            read_checkpoint(state, table);
            if (prm.time.adaptive ? prm.time.end_time < state.t - snapshot_tolerance() :
                                    n_steps < state.step)
              {
                std::ostringstream msg;
                msg << "lies before the time of the checkpoint to continue, "
                    << std::setprecision(10) << state.t << " s";
                throw ParameterError("Time/End time", msg.str());
              }
            std::cout << "Restart: continuing from " << checkpoint_path.string() << " after step "
                      << state.step << " (t = " << state.t << " s)" << std::endl;
          }
        catch (const ParameterError &)
          {
            throw;
          }
        catch (const std::exception &e)
          {
            throw ParameterError("Output/Directory", "cannot restart from " +
                                                       checkpoint_path.string() + ": " + e.what());
          }
        return state.step + 1;
      }
    if (!prm.time.initial_state.empty())
      {
        const std::string &file    = prm.time.initial_state;
        double             t_start = 0.;
        try
          {
            if (parameter_fingerprint.empty())
              throw std::runtime_error("this program does not say which parameters it runs");
            t_start = read_initial_state(file, state);
          }
        catch (const std::exception &e)
          {
            throw ParameterError("Time/Initial state",
                                 "cannot start from " + file + ": " + e.what());
          }
        // Fixed steps go on counting from the initial state's step; adaptive ones from it.
        const double steps = t_start / dt;
        if (!prm.time.adaptive && std::abs(steps - std::round(steps)) > 1e-6)
          {
            std::ostringstream msg;
            msg << "the initial state's time, " << std::setprecision(10) << t_start
                << " s, is not a whole number of steps of " << dt << " s";
            throw ParameterError("Time/Time step", msg.str());
          }
        state.step = prm.time.adaptive ? 0 : static_cast<unsigned int>(std::llround(steps));
        state.t    = t_start;
        if (prm.time.adaptive ? prm.time.end_time < t_start - snapshot_tolerance() :
                                n_steps < state.step)
          {
            std::ostringstream msg;
            msg << "lies before the initial state's time, " << std::setprecision(10) << t_start
                << " s";
            throw ParameterError("Time/End time", msg.str());
          }
        for (unsigned int k = 0; k < state.written.size(); ++k)
          state.written[k] = prm.output.output_times[k] <= t_start + snapshot_tolerance();
        // The error control has no history here: its first two steps are not judged.
        // The first row is the state the run starts from; its forces' time derivative is
        // that of the source's last step, as in the source's own row.
        const double h = last_step_size > 0. ? last_step_size : dt;
        set_time(t_start, t_start - h, prm.time.theta_for(h));
        table.append(table_row(t_start, NewtonInfo(), compute_functionals(solution), 0., {}));
        std::cout << "Initial state: " << file << " at t = " << t_start << " s" << std::endl;
        return state.step + 1;
      }
    if (restart)
      std::cout << "Restart: no checkpoint in " << prm.output.directory << ", starting at t = 0"
                << std::endl;
    write_due_snapshot(0., 0, state);
    return 1;
  }

  template <int dim>
  NewtonInfo
  FSIProblem<dim>::advance(const double t_begin, const double t_end, RunState &state,
                           unsigned int &cuts)
  {
    // The step [t_begin, t_end] is done in sub-steps of size h, h = dt first; a Newton
    // failure restores the sub-step's start (state and cell states, so that conversion is
    // evaluated again at the new sub-step's end time) and retries with h * factor, until the
    // floor. The next step is of size dt again.
    const double dt    = prm.time.time_step;
    NewtonInfo   info;
    double       h     = dt;
    double       t_old = t_begin;
    while (t_old < t_end - 1e-9 * dt)
      {
        const double          t           = (t_end - (t_old + h) < 1e-9 * dt) ? t_end : t_old + h;
        const StateVector     start_state = solution;
        const auto start_windkessel = outlets.levels;
        CellStates<dim>       start_cells; // copied only where conversion can change it
        if (cell_states.has_failure_zones())
          start_cells = cell_states;
        state.t_good = t_old;
        try
          {
            if (cell_states.has_failure_zones())
              convert_failed_cells(t);
            const NewtonInfo sub =
              do_time_step(t_old, t, prm.time.theta_for(t - t_old), state.largest_step_residual);
            state.largest_step_residual = std::max(state.largest_step_residual, sub.initial_residual);
            info.iterations += sub.iterations;
            info.jacobian_builds += sub.jacobian_builds;
            info.linear_iterations += sub.linear_iterations;
            info.final_residual = sub.final_residual;
            // Failure computed from the solution at t: the cells convert at t, and the steps
            // after this one see them as fluid. More than the limit: the step again, smaller.
            bool                            repeat  = false;
            const std::vector<std::uint64_t> failing = admitted_failures(t, t - t_old, repeat);
            if (repeat)
              {
                solution            = start_state;
                outlets.levels      = start_windkessel;
                cell_states         = start_cells;
                last_step_size      = 0.; // no predictor from the discarded step
                jacobian_is_current = false;
                ++cuts;
                h *= prm.time.step_cut_factor;
                continue;
              }
            convert_cells(failing, t);
            t_old = t;
          }
        catch (const NewtonFailure &e)
          {
            solution = start_state;
            if (cell_states.has_failure_zones())
              cell_states = start_cells;
            jacobian_is_current = false;
            const double h_new  = h * prm.time.step_cut_factor;
            if (h_new < prm.time.minimum_time_step)
              {
                // The floor is reached: the caller keeps the last converged state.
                std::ostringstream msg;
                msg << e.what() << " [after " << cuts << " time-step cut(s) in the step to t = "
                    << t_end << " s; a further cut to dt = " << h_new
                    << " s would go below Time/Minimum time step = "
                    << prm.time.minimum_time_step << " s]";
                // Lost because every line-search step inverted the mesh: an inversion, which
                // the message locates, not a convergence failure.
                if (!e.inversion.empty())
                  throw MeshInversion(msg.str());
                if (dynamic_cast<const NonFiniteState *>(&e))
                  throw NonFiniteState(msg.str());
                throw NewtonFailure(msg.str());
              }
            ++cuts;
            h = h_new;
            std::cout << "Time-step cut: Newton failed in the step from t = " << t_old
                      << " s to t = " << t << " s; retrying with dt = " << h << " s"
                      << std::endl;
          }
        catch (const std::exception &)
          {
            // Anything else (mesh inversion): the caller keeps the last converged state.
            solution = start_state;
            throw;
          }
      }
    return info;
  }

  template <int dim>
  void
  FSIProblem<dim>::write_due_snapshot(const double t, const unsigned int step, RunState &state)
  {
    if (!prm.output.write_snapshots)
      return;
    for (unsigned int k = 0; k < prm.output.output_times.size(); ++k)
      if (!state.written[k] && std::abs(prm.output.output_times[k] - t) <= snapshot_tolerance())
        {
          state.written[k] = true;
          write_snapshot(solution, t, "solution-" + Utilities::int_to_string(step, 6));
          break;
        }
  }

  template unsigned int FSIProblem<2>::convert_failed_cells(double);
  template typename FailureCriteria<2>::Field FSIProblem<2>::failure_field(const StateVector &) const;
  template void FSIProblem<2>::convert_cells(const std::vector<std::uint64_t> &, double);
  template typename FailureCriteria<3>::Field FSIProblem<3>::failure_field(const StateVector &) const;
  template void FSIProblem<3>::convert_cells(const std::vector<std::uint64_t> &, double);
  template std::vector<std::uint64_t> FSIProblem<2>::admitted_failures(double, double, bool &);
  template std::vector<std::uint64_t> FSIProblem<3>::admitted_failures(double, double, bool &);
  template void FSIProblem<2>::run();
  template unsigned int FSIProblem<2>::start_transient(RunState &, StepTable &);
  template NewtonInfo FSIProblem<2>::advance(double, double, RunState &, unsigned int &);
  template void FSIProblem<2>::write_due_snapshot(double, unsigned int, RunState &);
  template unsigned int FSIProblem<3>::convert_failed_cells(double);
  template void FSIProblem<3>::run();
  template unsigned int FSIProblem<3>::start_transient(RunState &, StepTable &);
  template NewtonInfo FSIProblem<3>::advance(double, double, RunState &, unsigned int &);
  template void FSIProblem<3>::write_due_snapshot(double, unsigned int, RunState &);
} // namespace aortic
