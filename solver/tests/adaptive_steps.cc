// Error-controlled time steps (Time/Adaptive) against an exact solution and against the
// theory of the control. A solid (St. Venant-Kirchhoff, mixed v-u form) with u = g(t) (0.05
// X^2, 0.04 X Y) m, quadratic in X so that Q2 represents it exactly and every error is the
// time discretisation's, and g(t) = sin^2(t) (t in s), so that the run starts from rest as
// the solver does. With Crank-Nicolson the local error is O(h^3) and the global error O(h^2);
// a control that keeps each step's local error at the tolerance tol takes steps h ~ tol^(1/3)
// and ends with a global error ~ tol^(2/3). So tol / 8 must take about twice the steps
// (checked within [1.6, 2.6]) and end with about a quarter of the error (ratio checked within
// [2.5, 6.5]); the error at T = 1 s must stay below the sum of the steps' tolerances; every
// step's estimate must be at most 1; the steps must land on the output time 0.5 s and end at
// T exactly. The shifted Crank-Nicolson scheme's theta = 1/2 + dt/s adds a local error of the
// same order, (theta - 1/2) dt^2 x'', which the estimate counts: its figures are printed,
// its estimates checked to be within the tolerance and its error against the same bound.
// A run's first two steps have too few levels before them for that estimate and are judged
// by step doubling (the step whole and as two halves, Richardson's estimate of the halves'
// error): from the exact state at rest, a run of one step ends with the error of that step
// alone, which the estimate must match within [0.8, 1.25] (its relative error is O(h), a
// few per cent at h = 0.01 s). The error is measured over the DoFs the step computes: the
// weights are zero on the Dirichlet boundaries' velocity and displacement DoFs (the data's
// values, exact whatever the step) and on the pressure, and 1 / tolerance on every other.
// (The steps after a conversion, backward Euler ones, are judged at first order: the
// pytest test_every_adaptive_step_after_a_conversion_is_judged.)
#include "common.h"
#include "manufactured.h"

#include <aortic/statistics_table.h>
#include <aortic/tags.h>

#include <deal.II/base/quadrature.h>
#include <deal.II/dofs/dof_tools.h>
#include <deal.II/fe/fe_values.h>
#include <deal.II/grid/grid_generator.h>

#include <cmath>
#include <filesystem>
#include <iomanip>

using namespace dealii;
using mms::Outer;

namespace
{
  double g(const double t) { return std::sin(t) * std::sin(t); }
  double dg(const double t) { return std::sin(2. * t); }
  double d2g(const double t) { return 2. * std::cos(2. * t); }

  const std::string solid_u = "sin(t)^2*0.05*x*x, sin(t)^2*0.04*x*y";
  const std::string solid_v = "sin(2*t)*0.05*x*x, sin(2*t)*0.04*x*y";

  struct Outcome
  {
    unsigned int        steps = 0;
    double              error = 0;          // largest nodal error of v [m/s] and u [m] at T
    double              largest_estimate = 0;
    std::vector<double> times;              // s, of the table's rows
  };

  // The error weights of @p problem against the DoFs of its Dirichlet boundaries (inlet and
  // channel wall, velocity and displacement), found here from the boundary ids.
  void
  check_error_weights(const aortic::FSIProblem<2> &problem, const double tolerance)
  {
    const auto &dofs = problem.get_dof_handler();
    const auto &fe   = problem.get_fe();
    const FEValuesExtractors::Vector velocity(0), displacement(2);
    const IndexSet free_motion = DoFTools::extract_dofs(
      dofs, fe.component_mask(velocity) | fe.component_mask(displacement));
    const IndexSet dirichlet = DoFTools::extract_boundary_dofs(
      dofs, fe.component_mask(velocity) | fe.component_mask(displacement),
      {aortic::tags::boundary::inlet, aortic::tags::boundary::channel_wall});
    const auto  &weight = problem.get_error_weights();
    unsigned int wrong = 0, weighted = 0;
    for (const auto i : dofs.locally_owned_dofs())
      {
        const double expected =
          free_motion.is_element(i) && !dirichlet.is_element(i) ? 1. / tolerance : 0.;
        wrong += std::abs(weight[i] - expected) > 1e-12 * expected;
        weighted += weight[i] != 0.;
      }
    CHECK(wrong == 0 && weighted > 0 && dirichlet.n_elements() > 0,
          "the error weights: 1 / tolerance on the free velocity and displacement DoFs, 0 on the "
          "Dirichlet boundaries' and the pressure (" + std::to_string(wrong) + " wrong)");
  }

  Outcome
  run(const std::string &scheme, const double tolerance, const double end_time = 1.,
      const bool check_weights = false)
  {
    const std::string directory = "adaptive_steps_output";
    std::filesystem::remove_all(directory);
    std::ostringstream tol;
    tol << std::setprecision(17) << tolerance;
    const std::string text = R"(
subsection Solid
  set Density = 1
  set Young's modulus = 26
  set Poisson's ratio = 0.3
  set Material ids = bar
end
subsection Output
  set Verbose = false
  set Write snapshots = true
  set Output times = )" + std::string(end_time > 0.5 ? "0.5" : "") + R"(
  set Directory = )" + directory + R"(
end
subsection Newton
  set Relative tolerance = 1e-12
  set Absolute tolerance = 1e-13
end
subsection Time
  set Steady = false
  set End time = )" + std::to_string(end_time) + R"(
  set Time step = 0.01
  set Scheme = )" + scheme + R"(
  set Adaptive = true
  set Velocity tolerance = )" + tol.str() + R"(
  set Displacement tolerance = )" + tol.str() + R"(
  set Maximum time step = 0.5
end
subsection Boundary conditions
  set Velocity = inlet: )" + solid_v + "; channel_wall: " + solid_v + R"(
  set Displacement = inlet: )" + solid_u + "; channel_wall: " + solid_u + R"(
end
)";
    const aortic::parameters::All prm = parameters_from(text);
    static mms::QuadraticSolid    exact_solution(g, dg, d2g);
    const mms::SolidData          sd{1., prm.solid.mu(), prm.solid.lambda()};
    aortic::ExtraSources<2>       sources = mms::solid_sources(exact_solution, sd);
    sources.traction_boundaries = {aortic::tags::boundary::outlet};
    aortic::FSIProblem<2> problem(prm, sources);
    GridGenerator::subdivided_hyper_cube(problem.get_triangulation(), 4, 0, 1, true);
    label_box(problem.get_triangulation(), [](const Point<2> &) { return aortic::tags::material::bar; });
    problem.setup();
    if (check_weights)
      check_error_weights(problem, tolerance);
    problem.run();

    // The nodal error of v and u at T, component by component.
    Outcome                      outcome;
    mms::AsFunction              exact(exact_solution);
    exact.set_time(end_time);
    const auto                  &fe = problem.get_fe();
    const Quadrature<2>          nodes(fe.base_element(0).get_unit_support_points());
    FEValues<2>                  fv(problem.get_mapping(), fe, nodes, update_quadrature_points);
    std::vector<types::global_dof_index> dofs(fe.n_dofs_per_cell());
    Vector<double>               value(5);
    for (const auto &cell : problem.get_dof_handler().active_cell_iterators())
      {
        fv.reinit(cell);
        cell->get_dof_indices(dofs);
        for (unsigned int i = 0; i < dofs.size(); ++i)
          if (const auto [c, k] = fe.system_to_component_index(i); c < 4)
            {
              exact.vector_value(fv.quadrature_point(k), value);
              outcome.error =
                std::max(outcome.error, std::abs(problem.get_solution()[dofs[i]] - value[c]));
            }
      }
    const auto table = aortic::read_statistics_table(std::filesystem::path(directory) /
                                                     "statistics.txt");
    outcome.times = table.at("time[s]");
    outcome.steps = outcome.times.size();
    for (const double e : table.at("error_estimate[1]"))
      outcome.largest_estimate = std::max(outcome.largest_estimate, e);
    return outcome;
  }

  bool
  has_time(const std::vector<double> &times, const double t)
  {
    for (const double s : times)
      if (std::abs(s - t) <= 1e-12)
        return true;
    return false;
  }
} // namespace

int
main(int argc, char **argv)
{
  Utilities::MPI::MPI_InitFinalize mpi(argc, argv, 1);
  const double tolerance = 1e-5; // m/s and m
  for (const std::string scheme : {"Crank-Nicolson", "shifted Crank-Nicolson"})
    {
      // One step of 0.01 s from the exact state at rest: its error is the step's own.
      const Outcome one = run(scheme, tolerance, 0.01, scheme == "Crank-Nicolson");
      const double  ratio = one.largest_estimate * tolerance / one.error;
      std::cout << scheme << ": the first step's doubling estimate "
                << one.largest_estimate * tolerance << ", its error " << one.error << " (ratio "
                << ratio << ")" << std::endl;
      CHECK(one.steps == 1 && ratio >= 0.8 && ratio <= 1.25,
            scheme + ": the first step's estimate (step doubling) is its error: ratio " +
              std::to_string(ratio));

      const Outcome a = run(scheme, tolerance), b = run(scheme, tolerance / 8.);
      std::cout << scheme << ": tolerance " << tolerance << ": " << a.steps << " steps, error "
                << a.error << "; tolerance " << tolerance / 8. << ": " << b.steps
                << " steps, error " << b.error << " (steps x " << double(b.steps) / a.steps
                << ", error / " << a.error / b.error << ")" << std::endl;
      for (const Outcome *o : {&a, &b})
        {
          CHECK(has_time(o->times, 0.5) && std::abs(o->times.back() - 1.) <= 1e-12,
                scheme + ": the steps land on the output time 0.5 s and end at 1 s");
          CHECK(o->largest_estimate <= 1.,
                scheme + ": every step's error estimate is within the tolerance");
        }
      CHECK(a.error <= a.steps * tolerance && b.error <= b.steps * tolerance / 8.,
            scheme + ": the error at T is below the sum of the steps' tolerances");
      if (scheme == "Crank-Nicolson")
        {
          const double steps = double(b.steps) / a.steps, ratio = a.error / b.error;
          CHECK(steps >= 1.6 && steps <= 2.6,
                "tolerance / 8 takes about twice the steps (h ~ tol^(1/3)): x " +
                  std::to_string(steps));
          CHECK(ratio >= 2.5 && ratio <= 6.5,
                "tolerance / 8 ends with about a quarter of the error (tol^(2/3)): / " +
                  std::to_string(ratio));
        }
    }
  std::filesystem::remove_all("adaptive_steps_output");
  return 0;
}
