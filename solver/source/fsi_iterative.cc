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
// whole elastic response. Eliminating u through the kinematic rows with A_uu ~ its
// diagonal D_u gives the velocity Schur complement
//   S_v = A_vv - A_vu D_u^-1 A_uv   (the solid's mass / dt plus theta^2 dt times stiffness),
// and the pressure's, in the SIMPLE way,
//   S_p = A_pp - A_pv diag(S_v)^-1 A_vp.
// One application of the preconditioner, to r = (r_v, r_u, r_p):
//   u* = AMG(A_uu) r_u;   r_v -= A_vu u*;  r_p -= A_pu u*
//   v* = AMG(S_v) r_v;    p = AMG(S_p) (r_p - A_pv v*);  v = AMG(S_v) (r_v - A_vp p)
//   u  = AMG(A_uu) (r_u - A_uv v)
// a block Gauss-Seidel sweep over (u, v, p) with the Schur complements in place of the
// diagonal blocks, each block inverted by one AMG V-cycle. It is rebuilt with every new
// Jacobian and kept while Newton reuses the Jacobian, as a factorization is.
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
        std::vector<types::global_dof_index> dofs(fe.n_dofs_per_cell());
        for (const auto &cell : dof_handler.active_cell_iterators())
          {
            cell->get_dof_indices(dofs);
            for (unsigned int i = 0; i < dofs.size(); ++i)
              {
                const unsigned int c = fe.system_to_component_index(i).first;
                blocks[dofs[i]]      = c < dim ? 0 : (c < 2 * dim ? 1 : 2);
                components[dofs[i]]  = c;
              }
          }
        block_preconditioner = std::make_unique<internal::BlockPreconditioner>();
        block_preconditioner->number(blocks, components, dim, locally_owned_dofs, mpi_communicator);
        block_preconditioner->direct_blocks = prm.linear_solver.block_solves == "MUMPS";
      }
    block_preconditioner->initialize(trilinos_matrix);
  }

  template <int dim>
  void
  FSIProblem<dim>::solve_iterative(const Vector<double> &rhs, Vector<double> &x)
  {
    TrilinosWrappers::MPI::Vector b(locally_owned_dofs, mpi_communicator),
      y(locally_owned_dofs, mpi_communicator);
    for (const auto i : locally_owned_dofs)
      b[i] = rhs[i];
    b.compress(VectorOperation::insert);
    const double target = prm.linear_solver.tolerance * b.l2_norm();
    SolverControl control(prm.linear_solver.max_iterations, target, false, false);
    SolverFGMRES<TrilinosWrappers::MPI::Vector> fgmres(
      control, SolverFGMRES<TrilinosWrappers::MPI::Vector>::AdditionalData(100));
    try
      {
        fgmres.solve(trilinos_matrix, y, b, *block_preconditioner);
      }
    catch (const SolverControl::NoConvergence &e)
      {
        // Newton judges the step by the residual it gives: a poor direction is rejected
        // there (line search, a fresh Jacobian) like any other.
        if (getenv("AORTIC_DEBUG"))
          std::cout << "      FGMRES: no convergence in " << e.last_step
                    << " iterations, |b - A x| / |b| = " << e.last_residual / b.l2_norm()
                    << std::endl;
      }
    linear_iterations += control.last_step();
    x.reinit(rhs.size());
    for (const auto i : locally_owned_dofs)
      x[i] = y[i];
    gather_owned(x);
    zero_constraints.distribute(x);
  }

  template void FSIProblem<2>::build_block_preconditioner();
  template void FSIProblem<2>::solve_iterative(const Vector<double> &, Vector<double> &);
  template void FSIProblem<3>::build_block_preconditioner();
  template void FSIProblem<3>::solve_iterative(const Vector<double> &, Vector<double> &);
} // namespace aortic
