// The cell size stiffening of the mesh motion (Mesh motion/Cell size stiffening) against the
// exact solution of a one-dimensional harmonic extension.
//
// A fluid column [0, 0.1] x [0, 0.7] m of three cells of heights h = 0.1, 0.2, 0.4 m, at rest,
// bottom fixed, top lifted by d = 0.01 m, sides natural. Without the J^-1 factor the mesh
// motion is -(alpha_K u_y')' = 0 with alpha_K = alpha_u (h_min / h_K)^chi constant in each
// cell: the flux alpha_K u_y' is one constant, so u_y is piecewise linear with slopes
// proportional to h_K^chi, and Q2 represents it exactly. At the cell interfaces
//   u_y(y_k) = d * sum_{j<k} h_j^(1+chi) / sum_j h_j^(1+chi).
// chi = 0 gives the uniform stretch u_y = d y / 0.7; chi = 1 moves the small bottom cell
// 4 times less per metre than chi = 0 would. Both quadratures of the mesh-motion term
// (Gauss, Gauss-Lobatto) integrate it exactly. Exact, so the tolerance is the solver's
// (Newton's 1e-9 relative residual on a linear problem: 1e-10 m).
#include "common.h"

#include <deal.II/grid/grid_generator.h>
#include <deal.II/numerics/vector_tools.h>

#include <cmath>

using namespace dealii;

namespace
{
  const std::vector<double> heights = {0.1, 0.2, 0.4}; // m, bottom to top
  const double              lift    = 0.01;            // m

  std::string
  parameters_text(const double chi, const std::string &quadrature)
  {
    return R"(
subsection Fluid
  set Material ids = 0
end
subsection Mesh motion
  set Jacobian stiffening = false
  set Cell size stiffening = )" +
           std::to_string(chi) + R"(
  set Quadrature = )" + quadrature + R"(
end
subsection Boundary conditions
  set Velocity = 2: 0, 0; 3: 0, 0
  set Displacement = 2: 0, 0; 3: 0, )" +
           std::to_string(lift) + R"(
end
subsection Time
  set Steady = true
end
)";
  }

  // u_y at height y [m] of the exact solution.
  double
  exact_u_y(const double y, const double chi)
  {
    double total = 0, below = 0, y0 = 0;
    for (const double h : heights)
      {
        const double w = std::pow(h, 1. + chi);
        total += w;
        below += w * std::clamp((y - y0) / h, 0., 1.);
        y0 += h;
      }
    return lift * below / total;
  }
} // namespace

int
main(int argc, char **argv)
{
  Utilities::MPI::MPI_InitFinalize mpi(argc, argv, 1);

  for (const std::string quadrature : {"Gauss", "Gauss-Lobatto"})
  for (const double chi : {0., 1., 2.})
    {
      aortic::FSIProblem<2> problem(parameters_from(parameters_text(chi, quadrature)));
      // Colorized: boundaries left 0, right 1, bottom 2, top 3 (and material ids by position,
      // reset to the one fluid id).
      GridGenerator::subdivided_hyper_rectangle(problem.get_triangulation(), {{0.1}, heights},
                                                Point<2>(0., 0.), Point<2>(0.1, 0.7), true);
      for (const auto &cell : problem.get_triangulation().active_cell_iterators())
        cell->set_material_id(0);
      problem.setup();
      problem.solve_steady();

      double max_error = 0;
      for (const double y : {0.05, 0.1, 0.2, 0.3, 0.45, 0.6})
        for (const double x : {0., 0.05, 0.1})
          {
            Vector<double> value(5);
            VectorTools::point_value(problem.get_mapping(), problem.get_dof_handler(), problem.get_solution(),
                                     Point<2>(x, y), value);
            max_error = std::max({max_error, std::abs(value[3] - exact_u_y(y, chi)),
                                  std::abs(value[2]), std::abs(value[0]), std::abs(value[1])});
          }
      std::cout << quadrature << ", chi = " << chi << ": u_y(0.1 m) = "
                << exact_u_y(0.1, chi) << " m, largest error " << max_error << " m" << std::endl;
      CHECK(max_error < 1e-10, quadrature << ", chi = " << chi << ": u piecewise linear with slopes ~ h^chi, v = 0");
    }
  return 0;
}
