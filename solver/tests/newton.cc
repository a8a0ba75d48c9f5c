// The nonlinear solver on a problem where its behaviour is known from theory: a
// St. Venant-Kirchhoff block clamped on one side and bent by its weight to a tip deflection of
// about 15 % of its length, far from the linear range.
//
// - Newton with the exact (AD) Jacobian converges quadratically: at the last iterations above
//   the round-off floor the observed order log(r_k+1 / r_k) / log(r_k / r_k-1) is about 2.
//   1.7 leaves room for the pre-asymptotic iterations and fails for any inexact Jacobian
//   (whose order is 1).
// - Jacobian reuse (a stale Jacobian while the residual contracts by 0.5 or better) builds
//   fewer Jacobians than it iterates, and reaches the same solution: both stop at a relative
//   residual of 1e-12, so they agree to 1e-8 relative in the state (the Jacobian's condition
//   number is far below 1e4 relative to that).
// - Load continuation: with the full load in one step Newton's line search cannot reach
//   the solution from rest within 4 iterations, and the steady solve then halves the load and
//   continues; the continued solve reaches the same solution.
// - The round-off floor: with every tolerance at 0 Newton can only stop where a step with a
//   fresh Jacobian no longer decreases the residual. With Newton/Round-off floor (1e-4 of the
//   initial residual) that is converged, at the same solution; with the floor at 0 the same
//   solve fails, as it did before the floor was recognised.
#include "common.h"

#include <aortic/tags.h>

#include <deal.II/grid/grid_generator.h>
#include <deal.II/numerics/vector_tools.h>

using namespace dealii;

namespace
{
  std::string
  block(const bool reuse, const unsigned int max_iterations, const std::string &extra = "")
  {
    return R"(
subsection Fluid
  set Material ids = fluid
end
subsection Solid
  set Density = 1
  set Young's modulus = 1000
  set Poisson's ratio = 0.3
  set Material ids = bar
  set Body force = 0, -60
end
subsection Time
  set Steady = true
end
subsection Output
  set Verbose = false
  set Write snapshots = false
end
subsection Newton
  set Absolute tolerance = 1e-14
  set Relative tolerance = 1e-12
  set Max iterations = )" +
           std::to_string(max_iterations) + R"(
  set Reuse Jacobian = )" +
           (reuse ? "true" : "false") + R"(
  set Reuse contraction = 0.5
)" + extra + R"(
end
subsection Boundary conditions
  set Velocity = inlet: 0, 0
  set Displacement = inlet: 0, 0
end
)";
  }

  struct Result
  {
    aortic::NewtonInfo info;
    aortic::StateVector state;
    double             tip_uy = 0; // m, the vertical displacement of the free corner (1, 1)
  };

  Result
  solve(const std::string &text)
  {
    aortic::FSIProblem<2> problem(parameters_from(text));
    GridGenerator::subdivided_hyper_rectangle(problem.get_triangulation(), {4, 4}, Point<2>(0, 0),
                                              Point<2>(1, 1), true);
    for (const auto &cell : problem.get_triangulation().active_cell_iterators())
      {
        cell->set_material_id(aortic::tags::material::bar);
        for (const auto &face : cell->face_iterators())
          if (face->at_boundary())
            face->set_boundary_id(face->boundary_id() == 0 ? aortic::tags::boundary::inlet :
                                                             aortic::tags::boundary::channel_wall);
      }
    problem.setup();
    Result r;
    r.info  = problem.solve_steady();
    r.state = problem.get_solution();
    Vector<double> value(5);
    VectorTools::point_value(problem.get_mapping(), problem.get_dof_handler(), r.state,
                             Point<2>(1, 1), value);
    r.tip_uy = value[3];
    return r;
  }

  void
  print(const std::string &what, const Result &r)
  {
    std::cout << what << ": " << r.info.load_steps << " load step(s), " << r.info.iterations
              << " iterations, " << r.info.jacobian_builds << " Jacobians, tip u_y = " << r.tip_uy
              << " m; residuals";
    for (const double x : r.info.history)
      std::cout << " " << x;
    std::cout << std::endl;
  }
} // namespace

int
main(int argc, char **argv)
{
  Utilities::MPI::MPI_InitFinalize mpi(argc, argv, 1);

  const Result exact = solve(block(false, 30));
  print("exact Jacobian", exact);
  CHECK(exact.info.load_steps == 1, "the full load in one step");
  CHECK(exact.tip_uy < -0.1, "the block bends far from the linear range (tip u_y < -0.1 m)");
  // The observed order at the last iterations above the round-off floor (1e-10 of the first
  // residual: below it the residual is round-off, not Newton's error).
  const auto  &h     = exact.info.history;
  double       order = 0;
  unsigned int used  = 0;
  for (std::size_t k = 1; k + 1 < h.size(); ++k)
    if (h[k + 1] > 1e-10 * h[0] && h[k] < 0.1 * h[0])
      {
        order = std::log(h[k + 1] / h[k]) / std::log(h[k] / h[k - 1]);
        ++used;
      }
  std::cout << "  observed order at the last iteration above round-off: " << order << std::endl;
  CHECK(used > 0 && order > 1.7, "quadratic convergence with the exact Jacobian");

  const Result reused = solve(block(true, 30));
  print("Jacobian reuse", reused);
  CHECK(reused.info.jacobian_builds < reused.info.iterations,
        "reuse builds fewer Jacobians than it iterates");
  aortic::StateVector diff = reused.state;
  diff -= exact.state;
  const double rel = diff.l2_norm() / exact.state.l2_norm();
  std::cout << "  |x_reuse - x_exact| / |x_exact| = " << rel << std::endl;
  CHECK(rel < 1e-8, "reuse reaches the same solution");

  const Result continued = solve(block(false, 4));
  print("at most 4 iterations per load step", continued);
  CHECK(continued.info.load_steps > 1, "the steady solve continues in the load");
  diff = continued.state;
  diff -= exact.state;
  const double rel_c = diff.l2_norm() / exact.state.l2_norm();
  std::cout << "  |x_continued - x_exact| / |x_exact| = " << rel_c << std::endl;
  CHECK(rel_c < 1e-8, "the continued solve reaches the same solution");

  const std::string no_tolerance = "  set Absolute tolerance = 0\n  set Relative tolerance = 0\n"
                                   "  set Update tolerance = 0\n";
  const Result floor = solve(block(false, 30, no_tolerance));
  print("no tolerance, round-off floor 1e-4", floor);
  CHECK(floor.info.final_residual <= 1e-4 * floor.info.initial_residual,
        "stopped at the floor, far below the initial residual");
  diff = floor.state;
  diff -= exact.state;
  CHECK(diff.l2_norm() / exact.state.l2_norm() < 1e-8, "the floor's solution is the solution");
  bool failed = false;
  try
    {
      solve(block(false, 30, no_tolerance + "  set Round-off floor = 0\n"));
    }
  catch (const aortic::NewtonFailure &e)
    {
      failed = true;
      std::cout << "  without the floor: " << std::string(e.what()).substr(0, 120) << std::endl;
    }
  CHECK(failed, "without the floor the same solve fails");
  return 0;
}
