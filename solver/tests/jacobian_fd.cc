// The Jacobian that Newton uses (Sacado AD of the cell residual) against central finite
// differences of the residual, on a small mesh with fluid and solid cells, a do-nothing
// boundary, random states and both steady and transient (theta = 0.6) forms, with and
// without a Windkessel (RCR) on the outlet, whose pressure depends on the flux through the
// whole outlet (a dense block the cells' AD does not see), and with the SUPG term (second
// derivatives of v and u, tau a function of the state). Both are the
// assembled ones Newton solves with, compared on the unconstrained rows and columns (the
// constrained rows of the residual are zero, their Jacobian rows the identity), and with the
// physiological scene's boundary and wall terms (backflow on both signs of v . n, foundation,
// Robin support) together with the Windkessel, in 2D and on a 3D box of hexahedra. Central
// differences with step h have error O(h^2 |R'''|) + O(eps |R| / h); with h ~ 1e-6 of each
// unknown's scale both are ~1e-9 relative, so a tolerance of 1e-6 on the largest entry
// difference (relative to the largest entry of its column) separates round-off from a
// wrong derivative, which shows up as O(1).
#include "common.h"

#include <aortic/tags.h>

#include <deal.II/grid/grid_generator.h>

#include <random>
#include <set>

using namespace dealii;

namespace
{
  // physiological: the outlet's backflow term (beta = 1, acting where v . n < 0), the
  // solid's foundation (spring and dashpot per volume) and the Robin support (spring and
  // dashpot) of the channel's walls, with the Windkessel: the physiological scene's terms.
  // The box [0, 1.5] x [0, 1] (x [0, 0.5] in 3D), its lower half the solid bar, the inlet at
  // x = 0, the outlet at x = 1.5, the other faces channel walls.
  template <int dim>
  void
  make_box(Triangulation<dim> &tria)
  {
    if constexpr (dim == 2)
      GridGenerator::subdivided_hyper_rectangle(tria, {3, 2}, Point<2>(0, 0), Point<2>(1.5, 1),
                                                true);
    else
      GridGenerator::subdivided_hyper_rectangle(tria, {3, 2, 1}, Point<3>(0, 0, 0),
                                                Point<3>(1.5, 1, 0.5), true);
    for (const auto &cell : tria.active_cell_iterators())
      {
        cell->set_material_id(cell->center()[1] < 0.5 ? aortic::tags::material::bar :
                                                        aortic::tags::material::fluid);
        for (const auto &face : cell->face_iterators())
          if (face->at_boundary())
            face->set_boundary_id(face->boundary_id() == 0 ? aortic::tags::boundary::inlet :
                                  face->boundary_id() == 1 ? aortic::tags::boundary::outlet :
                                                             aortic::tags::boundary::channel_wall);
      }
  }

  // The case on the box: fluid and solid, the inlet's Dirichlet data, a do-nothing outlet
  // with, as asked, a Windkessel, SUPG and the physiological terms.
  template <int dim>
  std::string
  case_text(const bool steady, const bool windkessel, const bool supg, const bool physiological,
            const bool no_slip = false)
  {
    const std::string zero_z = dim == 3 ? ", 0" : "";
    const std::string text = std::string(R"(
subsection Fluid
  set Density = 1.3
  set Kinematic viscosity = 0.07
  set Convection stabilization = )") + (supg ? "SUPG" : "none") + std::string(R"(
  set Material ids = fluid
  set Body force = 0.3, -1)") + zero_z + std::string(R"(
end
subsection Solid
  set Density = 2
  set Young's modulus = 40
  set Poisson's ratio = 0.35
  set Material ids = bar
  set Body force = 0, -2)") + zero_z + std::string(R"(
  set Foundation stiffness = )") + (physiological ? "3" : "0") + std::string(R"(
  set Foundation damping = )") + (physiological ? "0.5" : "0") + std::string(R"(
end
subsection Mesh motion
  set Alpha_u = 0.05
end
subsection Boundary conditions
  set Velocity = inlet: y*(1-y), 0)") + zero_z + (no_slip ? "; channel_wall: 0, 0" + zero_z : "") + std::string(R"(
  set Displacement = inlet: 0, 0)") + zero_z + std::string(R"(
  set Do-nothing outflow = outlet
  set Windkessel = )") + (windkessel ? "outlet: 0.7, 0.3, 1.1, 0.2, 0.5" : "") + std::string(R"(
  set Backflow stabilization = )") + (physiological ? "1" : "0") + std::string(R"(
  set Robin support = )") + (physiological ? "channel_wall: 2, 0.3" : "") + std::string(R"(
end
subsection Output
  set Verbose = false
end
subsection Time
  set Steady = )") + (steady ? "true" : "false") + R"(
  set Time step = 0.1
end
)";
    return text;
  }

  template <int dim>
  double
  check(const bool steady, const bool windkessel, const bool supg = false,
        const bool physiological = false)
  {
    const std::string text = case_text<dim>(steady, windkessel, supg, physiological);
    aortic::FSIProblem<dim> problem(parameters_from(text, dim));
    make_box(problem.get_triangulation());
    problem.setup();
    problem.set_time(0.5, 0.4, steady ? 1. : 0.6);

    // Random states: velocity and pressure O(1), displacement O(0.02) so that J stays near 1.
    std::mt19937                           gen(42);
    std::uniform_real_distribution<double> uni(-1, 1);
    const unsigned int                     n = problem.n_dofs();
    std::vector<double>                    scale(n);
    {
      std::vector<types::global_dof_index> dofs(problem.get_fe().n_dofs_per_cell());
      for (const auto &cell : problem.get_dof_handler().active_cell_iterators())
        {
          cell->get_dof_indices(dofs);
          for (unsigned int i = 0; i < dofs.size(); ++i)
            {
              const unsigned int c = problem.get_fe().system_to_component_index(i).first;
              scale[dofs[i]]       = (c >= dim && c < 2 * dim) ? 0.02 : 1.;
            }
        }
    }
    aortic::StateVector state = problem.make_state_vector(), old = state;
    for (unsigned int i = 0; i < n; ++i)
      {
        state[i] = scale[i] * uni(gen);
        old[i]   = scale[i] * uni(gen);
      }
    state.update_ghost_values(); // one process: no ghosts, but read as current
    if (physiological)
      {
        // The backflow term has a kink at v . n = 0: the outlet's velocities get both signs,
        // alternating from node to node, so that both of its branches are checked.
        std::set<types::global_dof_index>    on_outlet;
        std::vector<types::global_dof_index> dofs(problem.get_fe().n_dofs_per_cell());
        for (const auto &cell : problem.get_dof_handler().active_cell_iterators())
          for (const unsigned int f : cell->face_indices())
            if (cell->face(f)->at_boundary() &&
                cell->face(f)->boundary_id() == aortic::tags::boundary::outlet)
              {
                cell->get_dof_indices(dofs);
                for (unsigned int i = 0; i < dofs.size(); ++i)
                  if (problem.get_fe().system_to_component_index(i).first == 0 &&
                      problem.get_fe().has_support_on_face(i, f))
                    on_outlet.insert(dofs[i]);
              }
        // the outlet's Q2 nodes: 5 in 2D, 5 x 3 in 3D
        CHECK(on_outlet.size() == (dim == 2 ? 5u : 15u), "the outlet's Q2 nodes carry v_x");
        double sign = 1.;
        for (const auto d : on_outlet)
          {
            state[d] = sign * (0.2 + std::abs(state[d]));
            sign     = -sign;
          }
        state.update_ghost_values();
      }
    problem.set_state(state, old);
    problem.assemble_jacobian(state);

    aortic::StateVector r0, rp, rm, column, unit = problem.make_state_vector(), s = state;
    s.update_ghost_values(); // a copy holds the owned values only
    problem.assemble_residual(state, r0);
    std::vector<bool> free(n); // the constrained rows are exactly zero
    for (unsigned int i = 0; i < n; ++i)
      free[i] = r0[i] != 0.;
    double       worst  = 0;
    unsigned int n_free = 0;
    for (unsigned int j = 0; j < n; ++j)
      {
        if (!free[j])
          continue;
        ++n_free;
        unit[j] = 1.;
        problem.jacobian_vmult(unit, column);
        unit[j]        = 0.;
        const double h = 1e-6 * scale[j];
        s[j]           = state[j] + h;
        problem.assemble_residual(s, rp);
        s[j] = state[j] - h;
        problem.assemble_residual(s, rm);
        s[j] = state[j];
        double col_max = 0, col_diff = 0;
        for (unsigned int i = 0; i < n; ++i)
          if (free[i])
            {
              const double fd = (rp[i] - rm[i]) / (2 * h);
              col_max         = std::max(col_max, std::abs(column[i]));
              col_diff        = std::max(col_diff, std::abs(column[i] - fd));
            }
        if (col_max > 0)
          worst = std::max(worst, col_diff / col_max);
      }
    // Constrained: v and u at the inlet's Q2 nodes (Dirichlet), 5 x 4 DoFs in 2D and
    // 15 x 6 in 3D; a row that is zero for another reason would be a term lost, and is
    // caught here.
    const unsigned int dirichlet = dim == 2 ? 20 : 90;
    CHECK(n - n_free == dirichlet, "the inlet's Dirichlet DoFs are the only zero rows");
    std::cout << dim << "D, " << (steady ? "steady" : "transient") << (windkessel ? ", Windkessel" : "")
              << (supg ? ", SUPG" : "")
              << (physiological ? ", backflow, foundation, support" : "") << ": " << n << " DoFs, " << n_free
              << " unconstrained, max_j max_i |J_AD - J_FD| / max_i |J_AD| = " << worst << std::endl;
    return worst;
  }
  // On any number of processes: J w against the central difference (R(x + h w) - R(x - h w))
  // / 2h along random directions w, on the unconstrained rows, for the box with every
  // term of the physiological scene (12 cells, so that 2 processes each own cells and the
  // outlet's Windkessel rows lie on one of them while the other's cells touch them). The
  // directions are scaled as the unknowns (displacements 0.02); h = 1e-6 as above.
  double
  check_directions()
  {
    constexpr int         dim = 2;
    // no-slip walls: the outlet's rim DoFs are constrained, as the physiological scene's
    aortic::FSIProblem<2> problem(
      parameters_from(case_text<dim>(false, true, true, true, true), dim));
    GridGenerator::subdivided_hyper_rectangle(problem.get_triangulation(), {6, 2},
                                              Point<2>(0, 0), Point<2>(1.5, 1), true);
    label_box(problem.get_triangulation(), [](const Point<2> &c) {
      return c[1] < 0.5 ? aortic::tags::material::bar : aortic::tags::material::fluid;
    });
    problem.setup();
    problem.set_time(0.5, 0.4, 0.6);
    const unsigned int rank = Utilities::MPI::this_mpi_process(MPI_COMM_WORLD);
    std::mt19937                           gen(42 + rank);
    std::uniform_real_distribution<double> uni(-1, 1);
    // each process its own cells' DoFs, displacement-scaled; the owners' values then
    // everywhere (a DoF on two processes' cells is set by both, its owner's is kept)
    aortic::StateVector state = problem.make_state_vector(), old = state, scale = state;
    std::vector<types::global_dof_index> dofs(problem.get_fe().n_dofs_per_cell());
    for (const auto &cell : problem.get_dof_handler().active_cell_iterators())
      if (cell->is_locally_owned())
        {
          cell->get_dof_indices(dofs);
          for (unsigned int i = 0; i < dofs.size(); ++i)
            {
              const unsigned int c = problem.get_fe().system_to_component_index(i).first;
              scale[dofs[i]] = (c >= dim && c < 2 * dim) ? 0.02 : 1.;
            }
        }
    for (aortic::StateVector *v : {&state, &old})
      {
        for (unsigned int i = 0; i < v->locally_owned_size(); ++i)
          v->local_element(i) = scale.local_element(i) * uni(gen);
        v->update_ghost_values();
      }
    problem.set_state(state, old);
    problem.assemble_jacobian(state);
    aortic::StateVector r0 = problem.make_state_vector(), rp = r0, rm = r0, Jw = r0;
    problem.assemble_residual(state, r0);
    double worst = 0;
    for (unsigned int k = 0; k < 4; ++k)
      {
        aortic::StateVector w = problem.make_state_vector(), s = state;
        // free DoFs only: the Jacobian's constrained columns are eliminated
        for (unsigned int i = 0; i < w.locally_owned_size(); ++i)
          w.local_element(i) = r0.local_element(i) != 0. ? scale.local_element(i) * uni(gen) : 0.;
        w.update_ghost_values();
        problem.jacobian_vmult(w, Jw);
        const double h = 1e-6;
        s.add(h, w);
        s.update_ghost_values();
        problem.assemble_residual(s, rp);
        s.add(-2 * h, w);
        s.update_ghost_values();
        problem.assemble_residual(s, rm);
        double largest = 0, diff = 0;
        for (unsigned int i = 0; i < r0.locally_owned_size(); ++i)
          if (r0.local_element(i) != 0.)
            {
              const double fd = (rp.local_element(i) - rm.local_element(i)) / (2 * h);
              largest         = std::max(largest, std::abs(Jw.local_element(i)));
              diff            = std::max(diff, std::abs(Jw.local_element(i) - fd));
            }
        largest = Utilities::MPI::max(largest, MPI_COMM_WORLD);
        diff    = Utilities::MPI::max(diff, MPI_COMM_WORLD);
        worst   = std::max(worst, diff / largest);
      }
    // The constrained DoFs: their columns eliminated (J w = 0 on the free rows for a w that
    // is nonzero on constrained DoFs only) and their rows diagonal ((J w)_i / w_i the same
    // for two such w). A coupling added through constraints that miss a DoF breaks both.
    {
      aortic::StateVector w1 = problem.make_state_vector(), w2 = w1, J1 = w1, J2 = w1;
      for (unsigned int i = 0; i < w1.locally_owned_size(); ++i)
        if (r0.local_element(i) == 0.)
          {
            w1.local_element(i) = 1. + uni(gen) * uni(gen);
            w2.local_element(i) = 2. + uni(gen);
          }
      w1.update_ghost_values();
      w2.update_ghost_values();
      problem.jacobian_vmult(w1, J1);
      problem.jacobian_vmult(w2, J2);
      double free_rows = 0, off_diagonal = 0;
      for (unsigned int i = 0; i < r0.locally_owned_size(); ++i)
        if (r0.local_element(i) != 0.)
          free_rows = std::max(free_rows, std::abs(J1.local_element(i)));
        else
          {
            const double d1 = J1.local_element(i) / w1.local_element(i),
                         d2 = J2.local_element(i) / w2.local_element(i);
            off_diagonal = std::max(off_diagonal, std::abs(d1 - d2) / std::abs(d1));
          }
      free_rows    = Utilities::MPI::max(free_rows, MPI_COMM_WORLD);
      off_diagonal = Utilities::MPI::max(off_diagonal, MPI_COMM_WORLD);
      CHECK(free_rows == 0., "the constrained columns are eliminated from every free row");
      CHECK(off_diagonal < 1e-12, "the constrained rows are diagonal");
    }
    if (rank == 0)
      std::cout << "directions on " << Utilities::MPI::n_mpi_processes(MPI_COMM_WORLD)
                << " process(es), Windkessel, SUPG, backflow, foundation, support: "
                << problem.n_dofs() << " DoFs, max_i |J w - FD| / max_i |J w| = " << worst
                << std::endl;
    return worst;
  }
} // namespace

int
main(int argc, char **argv)
{
  Utilities::MPI::MPI_InitFinalize mpi(argc, argv, 1);
  // test_jacobian_fd directions: the directional check, for mpirun -np N
  if (argc > 1 && std::string(argv[1]) == "directions")
    {
      CHECK(check_directions() < 1e-6,
            "the distributed Jacobian with a Windkessel, SUPG, backflow, foundation and support "
            "matches finite differences along random directions");
      return 0;
    }
  CHECK(check<2>(true, false) < 1e-6, "steady Jacobian matches finite differences");
  CHECK(check<2>(false, false) < 1e-6, "transient Jacobian matches finite differences");
  CHECK(check<2>(true, true) < 1e-6, "steady Jacobian with a Windkessel outlet matches finite differences");
  CHECK(check<2>(false, true) < 1e-6, "transient Jacobian with a Windkessel outlet matches finite differences");
  CHECK(check<2>(true, false, true) < 1e-6, "steady Jacobian with SUPG matches finite differences");
  CHECK(check<2>(false, false, true) < 1e-6, "transient Jacobian with SUPG matches finite differences");
  CHECK(check<2>(true, true, false, true) < 1e-6,
        "steady Jacobian with backflow, foundation, support and Windkessel matches finite differences");
  CHECK(check<2>(false, true, true, true) < 1e-6,
        "transient Jacobian with backflow, foundation, support, Windkessel and SUPG matches finite "
        "differences");
  // 3D: hexahedra, the Windkessel's flux through a surface, the support on faces
  CHECK(check<3>(false, true, false, true) < 1e-6,
        "3D transient Jacobian with backflow, foundation, support and Windkessel matches finite "
        "differences");
  CHECK(check<3>(false, false, true) < 1e-6, "3D transient Jacobian with SUPG matches finite differences");
  return 0;
}
