// The iterative linear solver (Linear solver/Solver = FGMRES): flexible GMRES on the
// monolithic Jacobian with a block preconditioner for its velocity-displacement-pressure
// structure, algebraic multigrid (Trilinos ML) on each block, in the spirit of Jodlbauer,
// Langer, Wick and Wollner (2019).
//
// With the unknowns in blocks (v, u, p) the Jacobian reads
//
//       [ A_vv  A_vu  A_vp ]     momentum (fluid and solid)
//   J = [ A_uv  A_uu   0   ]     mesh motion (fluid), kinematics du/dt = v (solid)
//       [ A_pv  A_pu  A_pp ]     incompressibility (fluid), p pinned (solid)
//
// In the solid the wall's stiffness sits in A_vu, not on the diagonal, and A_uv = -theta M
// couples it back: a preconditioner that ignored the coupling would miss the solid's
// whole elastic response. In the solid's kinematic rows M u / dt - theta M v, A_uu^-1 A_uv
// = -theta dt I exactly, so u is eliminated without approximation there:
//   S_v = A_vv - A_vu diag(e) Pi   (the solid's mass / dt plus theta dt times A_vu),
// Pi pairing each displacement DoF with the velocity DoF of its support point, e = -theta
// dt on the solid's rows and 0 on the fluid's (where the mesh motion does not see v). (An
// earlier version used A_vu diag(A_uu)^-1 A_uv, which is not the solid's stiffness for Q2:
// with exact blocks it took 40-130 iterations per Newton step where this takes 27-33.)
// The pressure's Schur complement, in the SIMPLE way:
//   S_p = A_pp - A_pv diag(S_v)^-1 A_vp.
// One application of the preconditioner, to r = (r_v, r_u, r_p):
//   u* = A_uu^-1 r_u;   r_v -= A_vu u*;  r_p -= A_pu u*
//   v* = S_v^-1 r_v;    p = S_p^-1 (r_p - A_pv v*);  v = S_v^-1 (r_v - A_vp p)
//   u  = A_uu^-1 (r_u - A_uv v)
// a block Gauss-Seidel sweep over (u, v, p) with the Schur complements in place of the
// diagonal blocks. S_p^-1 is one AMG V-cycle. S_v^-1 and A_uu^-1 split their DoFs into the
// wall's (the solid cells') and the lumen's, with the wall's block solved by MUMPS and the
// lumen's by one AMG V-cycle (WallLumenInverse says why: AMG on the whole block does not
// converge). Linear solver/Block solves = MUMPS solves every block directly instead: the
// block structure's own quality. The preconditioner is rebuilt with every new Jacobian and
// kept while Newton reuses the Jacobian, as a factorization is.
#include "fsi_block_preconditioner.h"

#include <deal.II/lac/solver_control.h>
#include <deal.II/lac/solver_gmres.h>

namespace aortic
{
  template <int dim>
  void
  FSIProblem<dim>::build_block_preconditioner()
  {
    if (!block_preconditioner)
      {
        // the block of every DoF from its component: v (0..dim-1), u (dim..2dim-1), p
        std::vector<unsigned char> blocks(dof_handler.n_dofs(), 0), components(dof_handler.n_dofs(), 0);
        // each displacement DoF's velocity DoF: the same component and support point (v and
        // u have the same element, so the same index within their scalar element)
        std::vector<types::global_dof_index> partner(dof_handler.n_dofs(), 0);
        // each pressure DoF's shape function in its cell (FE_DGP's: 0 the constant, then
        // the linear ones)
        std::vector<unsigned char> pressure_shape(dof_handler.n_dofs(), 0);
        std::vector<types::global_dof_index> dofs(fe.n_dofs_per_cell());
        std::map<std::pair<unsigned int, unsigned int>, unsigned int> local_velocity;
        for (unsigned int i = 0; i < fe.n_dofs_per_cell(); ++i)
          if (fe.system_to_component_index(i).first < dim)
            local_velocity[fe.system_to_component_index(i)] = i;
        for (const auto &cell : dof_handler.active_cell_iterators())
          {
            if (cell->is_artificial()) // no DoFs here: those of the owned and ghost cells
              continue;
            cell->get_dof_indices(dofs);
            for (unsigned int i = 0; i < dofs.size(); ++i)
              {
                const auto [c, index] = fe.system_to_component_index(i);
                blocks[dofs[i]]      = c < dim ? 0 : (c < 2 * dim ? 1 : 2);
                components[dofs[i]]  = c;
                if (c >= dim && c < 2 * dim)
                  partner[dofs[i]] = dofs[local_velocity.at({c - dim, index})];
                if (c == 2 * dim)
                  pressure_shape[dofs[i]] = index;
              }
          }
        // Known here for the DoFs of this process's own and ghost cells; the numbering of
        // the blocks needs every DoF's, alike on every process: from the DoFs' owners.
        share_owned_entries(blocks);
        share_owned_entries(components);
        block_preconditioner = std::make_unique<internal::BlockPreconditioner>();
        block_preconditioner->number(blocks, components, partner, pressure_shape,
                                     fe.base_element(2).n_dofs_per_cell(), dim,
                                     locally_owned_dofs, mpi_communicator);
        block_preconditioner->direct_blocks = prm.linear_solver.block_solves == "MUMPS";
      }
    // the wall's velocity and displacement DoFs: those of the solid cells now (cells
    // convert)
    std::vector<unsigned char>           in_wall(dof_handler.n_dofs(), 0);
    std::vector<types::global_dof_index> dofs(fe.n_dofs_per_cell());
    for (const auto &cell : dof_handler.active_cell_iterators())
      if (!cell->is_artificial() && !is_fluid_cell(cell))
        {
          cell->get_dof_indices(dofs);
          for (unsigned int i = 0; i < dofs.size(); ++i)
            if (fe.system_to_component_index(i).first < 2 * dim)
              in_wall[dofs[i]] = 1;
        }
    share_owned_entries(in_wall); // it numbers the wall's and the lumen's DoFs, as above
    block_preconditioner->initialize(trilinos_matrix, in_wall);
  }

  template <int dim>
  void
  FSIProblem<dim>::solve_iterative(const StateVector &rhs, StateVector &x)
  {
    TrilinosWrappers::MPI::Vector b(locally_owned_dofs, mpi_communicator),
      y(locally_owned_dofs, mpi_communicator);
    for (const auto i : locally_owned_dofs)
      b[i] = rhs[i];
    b.compress(VectorOperation::insert);
    const double b_norm = b.l2_norm();
    const double target = prm.linear_solver.tolerance * b_norm;
    SolverControl control(prm.linear_solver.max_iterations, target, false, false);
    SolverFGMRES<TrilinosWrappers::MPI::Vector> fgmres(
      control,
      SolverFGMRES<TrilinosWrappers::MPI::Vector>::AdditionalData(prm.linear_solver.restart_length));
    linear_shortfall.clear();
    try
      {
        // The Jacobian: the cells' matrix and the outlets' rank-one terms (their Coupling),
        // which the preconditioner, built from the matrix, leaves out.
        const auto                                &oc = outlets.coupling;
        std::vector<TrilinosWrappers::MPI::Vector> load(oc.load.size()), gradient(oc.load.size());
        for (unsigned int k = 0; k < oc.load.size(); ++k)
          {
            load[k].reinit(locally_owned_dofs, mpi_communicator);
            gradient[k].reinit(locally_owned_dofs, mpi_communicator);
            for (const auto i : locally_owned_dofs)
              {
                load[k][i]     = oc.load[k][i];
                gradient[k][i] = oc.flux_gradient[k][i];
              }
            load[k].compress(VectorOperation::insert);
            gradient[k].compress(VectorOperation::insert);
          }
        struct Jacobian
        {
          const TrilinosWrappers::SparseMatrix             &matrix;
          const std::vector<double>                        &slope;
          const std::vector<TrilinosWrappers::MPI::Vector> &load, &gradient;
          void
          vmult(TrilinosWrappers::MPI::Vector &dst, const TrilinosWrappers::MPI::Vector &src) const
          {
            matrix.vmult(dst, src);
            for (unsigned int k = 0; k < load.size(); ++k)
              dst.add(slope[k] * (gradient[k] * src), load[k]);
          }
        } jacobian{trilinos_matrix, oc.slope, load, gradient};
        fgmres.solve(jacobian, y, b, *block_preconditioner);
      }
    catch (const SolverControl::NoConvergence &)
      {
        // Newton judges the step by the residual it gives: a poor direction is rejected
        // there (line search, a fresh Jacobian) like any other, and its report says this.
        std::ostringstream why;
        why << "the last FGMRES solve stopped at |b - A x| / |b| = " << std::scientific
            << std::setprecision(2) << control.last_value() / b_norm << " after "
            << control.last_step() << " iterations (Linear solver/Tolerance = "
            << prm.linear_solver.tolerance << ", Max iterations = "
            << prm.linear_solver.max_iterations << ")";
        linear_shortfall = why.str();
      }
    linear_iterations += control.last_step();
    if (getenv("AORTIC_DEBUG"))
      std::cout << "      FGMRES: " << control.last_step() << " iterations, |b - A x| / |b| = "
                << control.last_value() / b_norm << std::endl;
    x.reinit(partitioner);
    for (const auto i : locally_owned_dofs)
      x[i] = y[i];
    zero_constraints.distribute(x);
  }

  template void FSIProblem<2>::build_block_preconditioner();
  template void FSIProblem<2>::solve_iterative(const StateVector &, StateVector &);
  template void FSIProblem<3>::build_block_preconditioner();
  template void FSIProblem<3>::solve_iterative(const StateVector &, StateVector &);
} // namespace aortic
