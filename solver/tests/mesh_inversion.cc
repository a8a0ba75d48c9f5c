// Mesh inversion is found where it happens first: at the cell's nodes, not only at the
// Gauss points: a mesh inversion is reported, not computed on.
//
// One fluid cell [0, 1]^2 m with the displacement u = (-c x y, 0), which Q2 represents
// exactly. Then F = [[1 - c y, -c x], [0, 1]] and J = 1 - c y [1], smallest on the top edge
// y = 1. For c = 1.05 the top vertices have J = -0.05 while the highest Gauss point,
// y = (1 + sqrt(3/5)) / 2, still has J = 0.069 > 0: a Gauss-point check would pass an
// inverted cell. Exact values, so the tolerance is round-off (1e-12).
#include "common.h"

#include <deal.II/grid/grid_generator.h>

#include <cmath>

using namespace dealii;

namespace
{
  const std::string parameters_text = R"(
subsection Fluid
  set Material ids = 0
end
subsection Time
  set Steady = false
end
)";

  // The state u = (-c x y, 0) [m] at the nodes of the displacement components, v = p = 0.
  aortic::StateVector
  shear(const aortic::FSIProblem<2> &problem, const double c)
  {
    const FiniteElement<2>              &fe = problem.get_fe();
    std::vector<types::global_dof_index> dofs(fe.n_dofs_per_cell());
    aortic::StateVector                  state = problem.make_state_vector();
    for (const auto &cell : problem.get_dof_handler().active_cell_iterators())
      {
        cell->get_dof_indices(dofs);
        for (unsigned int i = 0; i < dofs.size(); ++i)
          if (fe.system_to_component_index(i).first == 2) // u_x
            {
              const auto        base = fe.system_to_base_index(i);
              const Point<2>    X    = fe.base_element(base.first.first).unit_support_point(base.second);
              state[dofs[i]] = -c * X[0] * X[1];
            }
      }
    state.update_ghost_values();
    return state;
  }
} // namespace

int
main(int argc, char **argv)
{
  Utilities::MPI::MPI_InitFinalize mpi(argc, argv, 1);

  aortic::FSIProblem<2> problem(parameters_from(parameters_text));
  GridGenerator::hyper_cube(problem.get_triangulation(), 0., 1.);
  problem.setup();
  aortic::StateVector residual;

  const double y_gauss_top = 0.5 * (1. + std::sqrt(0.6)); // highest of 3 Gauss points
  const double c_inverted  = 1.05;
  CHECK(1. - c_inverted * y_gauss_top > 0.05, "the Gauss points alone see J > 0 at c = 1.05");

  // A sound cell: J = 1 - 0.95 = 0.05 at the top, reported as such.
  aortic::StateVector state = shear(problem, 0.95);
  bool thrown = false;
  try
    {
      problem.assemble_residual(state, residual);
    }
  catch (const aortic::MeshInversion &)
    {
      thrown = true;
    }
  CHECK(!thrown, "J = 0.05 > 0 at the nodes: no inversion reported");
  const double min_J_sound = problem.compute_functionals(state).min_J_fluid;
  CHECK(std::abs(min_J_sound - 0.05) < 1e-12,
        "the table's min J is the nodal minimum 0.05 (got " << min_J_sound << ")");

  // An inverted cell: J = -0.05 at the top vertices.
  state = shear(problem, c_inverted);
  const double min_J_inverted = problem.compute_functionals(state).min_J_fluid;
  CHECK(std::abs(min_J_inverted - (1. - c_inverted)) < 1e-12,
        "the table's min J is -0.05 (got " << min_J_inverted << ")");
  std::string message;
  try
    {
      problem.assemble_residual(state, residual);
    }
  catch (const aortic::MeshInversion &e)
    {
      message = e.what();
    }
  std::cout << "message: " << message << std::endl;
  CHECK(message.find("det F = -0.05") != std::string::npos,
        "the inversion is reported with its det F");
  CHECK(message.find(", 1) m") != std::string::npos, "and located on the top edge y = 1 m");
  return 0;
}
