// Rupture by cell conversion, unit level: on a tiny 8 x 4 mesh with known indicators, a cell converts
// exactly when phi at its centre is <= 0 (ties included), never reverts, and cells outside
// every zone never convert; converted cells take the pressure of the fluid they connect to;
// bad failure zones are rejected naming the entry.
//
// The reference is computed here, independently of muparser and of the solver: the same
// indicators written in C++, and "converted at t_n" <=> "phi(X_c, t_k) <= 0 for some k <= n",
// the conversion time being the first such t_k. All cell centres and the tie values are
// binary fractions, so the ties phi = 0 are exact in floating point and the comparison
// is exact (no tolerance). The pressure check has tolerance 1e-12 relative: an L2
// projection of a constant on a cell with 3 Gauss points per direction, round-off only.
#include "common.h"

#include <aortic/rupture.h>
#include <aortic/tags.h>

#include <deal.II/base/quadrature_lib.h>
#include <deal.II/fe/fe_values.h>
#include <deal.II/grid/grid_generator.h>

#include <cmath>

using namespace dealii;
namespace material = aortic::tags::material;

namespace
{
  // Rows of the 8 x 4 mesh of [0, 1] x [0, 0.5] m, bottom to top.
  const types::material_id row_material[4] = {material::fluid, material::rupturable_layer,
                                              material::flap, material::outer_wall};

  std::string
  parameters_text(const std::string &zones)
  {
    return R"(
subsection Fluid
  set Material ids = fluid
end
subsection Solid
  set Material ids = rupturable_layer, flap, outer_wall
end
subsection Boundary conditions
  set Constants = x0=0.3125
end
subsection Time
  set Steady = false
end
subsection Rupture
  set Failure zones = )" +
           zones + "\nend\n";
  }

  const std::string zones =
    "rupturable_layer: x - x0 - 0.25*t; flap: x - 0.5 + 0.3*sin(2*pi*t)";

  // The same indicators in C++: phi [m] of the centre X_c [m] at t [s]; no zone: +inf.
  double
  phi_reference(const types::material_id m, const Point<2> &X, const double t)
  {
    if (m == material::rupturable_layer)
      return X[0] - 0.3125 - 0.25 * t;
    if (m == material::flap)
      return X[0] - 0.5 + 0.3 * std::sin(2 * M_PI * t);
    return std::numeric_limits<double>::infinity();
  }

  void
  make_mesh(Triangulation<2> &tria)
  {
    GridGenerator::subdivided_hyper_rectangle(tria, {8, 4}, Point<2>(0, 0), Point<2>(1, 0.5));
    for (const auto &cell : tria.active_cell_iterators())
      cell->set_material_id(row_material[static_cast<int>(cell->center()[1] / 0.125)]);
  }

  void
  expect_error(const std::string &text, const bool at_setup, const std::string &needle,
               const std::string &what)
  {
    try
      {
        aortic::FSIProblem<2> problem(parameters_from(text));
        if (at_setup)
          {
            make_mesh(problem.get_triangulation());
            problem.setup();
          }
      }
    catch (const aortic::ParameterError &e)
      {
        const std::string msg = e.what();
        CHECK(msg.find("Rupture/Failure zones") != std::string::npos ||
                msg.find(needle) != std::string::npos,
              what + " is rejected naming the entry (message: " + msg + ")");
        CHECK(msg.find(needle) != std::string::npos, what + ": the message says '" + needle + "'");
        return;
      }
    CHECK(false, what + " is rejected");
  }
} // namespace

int
main(int argc, char **argv)
{
  Utilities::MPI::MPI_InitFinalize mpi(argc, argv, 1);

  // ---------------------------------------------------------------- conversion
  aortic::FSIProblem<2> problem(parameters_from(parameters_text(zones)));
  make_mesh(problem.get_triangulation());
  problem.setup();
  const unsigned int n_cells = problem.get_triangulation().n_active_cells();
  CHECK(n_cells == 32 && problem.get_cell_states().size() == n_cells, "32 cells, one state each");

  // Pressure p0 = 7.5 Pa in the fluid: the first FE_DGP shape function is the constant 1
  // (Legendre basis), which the loop over quadrature points below verifies.
  const double                         p0 = 7.5; // Pa
  const FiniteElement<2>              &fe = problem.get_fe();
  std::vector<types::global_dof_index> dofs(fe.n_dofs_per_cell());
  {
    aortic::StateVector state = problem.make_state_vector();
    for (const auto &cell : problem.get_dof_handler().active_cell_iterators())
      if (cell->material_id() == material::fluid)
        {
          cell->get_dof_indices(dofs);
          for (unsigned int i = 0; i < dofs.size(); ++i)
            if (fe.system_to_component_index(i) == std::make_pair(4u, 0u))
              state[dofs[i]] = p0;
        }
    problem.set_state(state, problem.get_old_solution());
  }
  const QGauss<2> quad(3);
  FEValues<2>     fev(problem.get_mapping(), fe, quad, update_values);
  auto pressure_deviation = [&](const DoFHandler<2>::active_cell_iterator &cell) {
    fev.reinit(cell);
    std::vector<Vector<double>> values(quad.size(), Vector<double>(5));
    fev.get_function_values(problem.get_solution(), values);
    double dev = 0;
    for (const auto &v : values)
      dev = std::max(dev, std::abs(v[4] - p0));
    return dev;
  };
  double fluid_dev = 0;
  for (const auto &cell : problem.get_dof_handler().active_cell_iterators())
    if (cell->material_id() == material::fluid)
      fluid_dev = std::max(fluid_dev, pressure_deviation(cell));
  CHECK(fluid_dev < 1e-12 * p0, "the fluid holds p = 7.5 Pa at every quadrature point");

  // Times t_k = k/8 s, k = 0..8; ties phi = 0 at the layer's centres for k = 0, 4, 8.
  std::vector<int>    ever_converted(n_cells, 0);
  std::vector<double> first_time(n_cells, -1.);
  unsigned int        ties = 0, reverting = 0, total_expected = 0;
  for (unsigned int k = 0; k <= 8; ++k)
    {
      const double       t         = k / 8.;
      const unsigned int converted = problem.convert_failed_cells(t);
      unsigned int       expected_new = 0;
      for (const auto &cell : problem.get_triangulation().active_cell_iterators())
        {
          const unsigned int i   = cell->active_cell_index();
          const double       phi = phi_reference(cell->material_id(), cell->center(), t);
          ties += (phi == 0.);
          if (phi <= 0. && !ever_converted[i])
            {
              ever_converted[i] = 1;
              first_time[i]     = t;
              ++expected_new;
            }
          // A state-based rule (phi <= 0 now) would turn these back: monotonicity keeps them.
          reverting += (ever_converted[i] && phi > 0.);
          const auto state = problem.get_cell_states().state(i);
          const auto expected =
            ever_converted[i] ? aortic::CellState::converted :
            cell->material_id() == material::fluid ? aortic::CellState::fluid :
                                                     aortic::CellState::solid;
          if (state != expected || problem.get_cell_states().conversion_time(i) != first_time[i])
            {
              std::cerr << "cell at " << cell->center() << " (material "
                        << int(cell->material_id()) << ") at t = " << t << ": state "
                        << int(state) << ", expected " << int(expected) << "; conversion time "
                        << problem.get_cell_states().conversion_time(i) << ", expected "
                        << first_time[i] << std::endl;
              CHECK(false, "every cell has the reference state and conversion time");
            }
        }
      total_expected += expected_new;
      CHECK(converted == expected_new && problem.get_cell_states().n_converted() == total_expected,
            "t = " + std::to_string(t) + " s: " + std::to_string(converted) +
              " cells converted now, " + std::to_string(total_expected) + " so far, as expected");
      if (k == 0)
        {
          // Every cell converted at t = 0 connects to the fluid row through converted cells,
          // so all take the fluid's pressure.
          double dev = 0;
          for (const auto &cell : problem.get_dof_handler().active_cell_iterators())
            if (problem.get_cell_states().state(cell->active_cell_index()) ==
                aortic::CellState::converted)
              dev = std::max(dev, pressure_deviation(cell));
          CHECK(dev < 1e-12 * p0, "converted cells start with the neighbouring fluid pressure");
        }
    }
  CHECK(ties == 3, "the run met the three exact ties phi = 0 (they converted: checked above)");
  CHECK(reverting > 0, "phi > 0 again at converted flap cells (they did not revert)");
  unsigned int outside = 0;
  for (const auto &cell : problem.get_triangulation().active_cell_iterators())
    if (cell->material_id() == material::fluid || cell->material_id() == material::outer_wall)
      outside += problem.get_cell_states().state(cell->active_cell_index()) ==
                 (cell->material_id() == material::fluid ? aortic::CellState::fluid :
                                                           aortic::CellState::solid);
  CHECK(outside == 16, "the 16 cells outside every zone kept their state");

  // A converted region that no fluid reaches (a closed false lumen) starts from the mean
  // normal stress of its solid state. Uniform stretch u = (eps x, 0), F = diag(1 + eps, 1):
  // E = diag(e, 0) with e = eps + eps^2/2, S = diag((2 mu + lambda) e, lambda e) and the
  // Cauchy stress sigma = F S F^T / J = diag((1 + eps)(2 mu + lambda) e, lambda e/(1 + eps)),
  // so p = -(sigma_xx + sigma_yy)/2. u is exactly in Q2 and p is a constant, so the check is
  // to round-off: 1e-10 relative.
  {
    aortic::FSIProblem<2> closed(parameters_from(parameters_text("outer_wall: -1")));
    make_mesh(closed.get_triangulation());
    closed.setup();
    const double   eps = 0.01; // 1
    aortic::StateVector stretched = closed.make_state_vector();
    for (const auto &cell : closed.get_dof_handler().active_cell_iterators())
      {
        cell->get_dof_indices(dofs);
        for (unsigned int i = 0; i < dofs.size(); ++i)
          if (fe.system_to_component_index(i).first == 2)
            {
              const auto base = fe.system_to_base_index(i);
              const Point<2> unit =
                fe.base_element(base.first.first).get_unit_support_points()[base.second];
              stretched[dofs[i]] =
                eps * closed.get_mapping().transform_unit_to_real_cell(cell, unit)[0];
            }
      }
    closed.set_state(stretched, closed.get_old_solution());
    CHECK(closed.convert_failed_cells(0.) == 8, "the 8 outer-wall cells convert");
    const double mu = closed.get_parameters().solid.mu(), lambda = closed.get_parameters().solid.lambda(); // Pa
    const double e  = eps + eps * eps / 2;
    const double p_expected =
      -0.5 * ((1 + eps) * (2 * mu + lambda) * e + lambda * e / (1 + eps)); // Pa
    FEValues<2> fev_c(closed.get_mapping(), fe, quad, update_values);
    double      dev = 0;
    for (const auto &cell : closed.get_dof_handler().active_cell_iterators())
      if (cell->material_id() == material::outer_wall)
        {
          fev_c.reinit(cell);
          std::vector<Vector<double>> values(quad.size(), Vector<double>(5));
          fev_c.get_function_values(closed.get_solution(), values);
          for (const auto &v : values)
            dev = std::max(dev, std::abs(v[4] - p_expected));
        }
    std::cout << "  expected start pressure " << p_expected << " Pa, deviation " << dev << " Pa"
              << std::endl;
    CHECK(dev < 1e-10 * std::abs(p_expected),
          "an isolated converted region starts from its solid mean stress -tr(sigma)/2");
  }

  // Scenes without failure zones: no conversion at all.
  {
    aortic::FSIProblem<2> plain(parameters_from(parameters_text("")));
    make_mesh(plain.get_triangulation());
    plain.setup();
    CHECK(!plain.get_cell_states().has_failure_zones() && plain.convert_failed_cells(1e9) == 0 &&
            plain.get_cell_states().n_converted() == 0,
          "no failure zones: nothing converts");
  }

  // ---------------------------------------------------------------- bad input
  expect_error(parameters_text("rupturable_layer: x - (0.025"), false, "does not parse",
               "an indicator that does not parse");
  expect_error(parameters_text("rupturable_layer: x - q*t"), false, "does not parse",
               "an indicator with an unknown variable");
  expect_error(parameters_text("rupturable_layer x - 0.025"), false, "materials: phi",
               "a zone without a colon");
  expect_error(parameters_text("aorta: x - 0.025"), false, "aorta", "an unknown material name");
  expect_error(parameters_text("fluid: x - 0.025"), false, "fluid already", "a fluid material");
  expect_error(parameters_text("lower_wall: x - 0.025"), false, "Solid/Material ids",
               "a material that is not solid");
  {
    std::string text = parameters_text("entry_tear: x - 0.025");
    text.replace(text.find("rupturable_layer, flap"), 22, "rupturable_layer, flap, entry_tear");
    expect_error(text, true, "does not occur in the mesh",
                 "a zone material the mesh lacks (found by setup)");
  }
  expect_error(parameters_text("") + "subsection Time\n set Step cut factor = 1\nend\n", false,
               "Time/Step cut factor", "a step cut factor of 1");
  expect_error(parameters_text("") + "subsection Time\n set Minimum time step = 0\nend\n", false,
               "Time/Minimum time step", "a zero minimum time step");
  return 0;
}
