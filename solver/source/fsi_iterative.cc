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
// The pressure's Schur complement S_p = A_pp - A_pv S_v^-1 A_vp, with Q = diag(S_v):
// - SIMPLE (Linear solver/Pressure Schur complement = SIMPLE): S_p ~ L = A_pp - A_pv Q^-1
//   A_vp. Not mesh-robust: Q^-1 is no approximation of S_v^-1 where convection and SUPG's
//   streamline diffusion (both grow as 1/h at a fixed time step) count.
// - LSC, the least-squares commutator (Elman, Howle, Shadid, Shuttleworth, Tuminaro 2006,
//   "scaled BFBt"): S_p^-1 ~ L^-1 X L^-1 with X = A_pp - A_pv Q^-1 S_v Q^-1 A_vp, applied
//   as products, never formed. In the fluid it is the commutator's -(B Q^-1 B^T)^-1 (B
//   Q^-1 F Q^-1 B^T) (B Q^-1 B^T)^-1 (B = A_pv, B^T ~ A_vp, F = S_v); in the solid, where
//   the pressure is pinned (A_pv = 0, A_vp = 0), it is A_pp^-1 exactly. With every block
//   by MUMPS it takes 15.2, 17.0, 19.4 FGMRES iterations per Newton step on the
//   physiological scene's levels 0-2 at peak systole (1.12 and 1.14 times per level),
//   SIMPLE 20.5, 30.4, 46.4 (1.48, 1.52): the block structure is then mesh-robust, and
//   what grows is the AMG of L (docs/tutorials/mpi_3d.md).
// L^-1 (Linear solver/Pressure coarse space = Q1): smoothed aggregation on the
// discontinuous pressure misses its smooth part more as the mesh is refined (an exact L
// took 28.5 FGMRES iterations per Newton step on level 2, one V-cycle 40.3). So two levels,
// as for discontinuous Galerkin (Dobrev, Lazarov, Vassilevski, Zikatanov 2006): a V-cycle
// of that AMG, a correction from the continuous Q1 pressures on the same cells, P (P^T L
// P)^-1 P^T with P the L2 projection of Q1 onto each cell's pressure basis and (P^T L P)^-1
// by AMG, and the V-cycle again: 17.8, 20.5, 28.0 on levels 0-2 with LSC. (P over the
// lumen's cells only, leaving out the wall's pinned pressure, took 76 against 58.5 on the
// paper's case's level 1, with its conversions, and 26.7 against 28.0 at peak systole.)
// One application of the preconditioner, to r = (r_v, r_u, r_p):
//   u* = A_uu^-1 r_u;   r_v -= A_vu u*;  r_p -= A_pu u*
//   v* = S_v^-1 r_v;    p = S_p^-1 (r_p - A_pv v*);  v = S_v^-1 (r_v - A_vp p)
//   u  = A_uu^-1 (r_u - A_uv v)
// a block Gauss-Seidel sweep over (u, v, p) with the Schur complements in place of the
// diagonal blocks. S_v^-1 and A_uu^-1 split their DoFs into the wall's (the solid cells')
// and the lumen's, with the wall's block solved by MUMPS and the lumen's by one AMG
// V-cycle (WallLumenInverse says why: AMG on the whole block does not converge). Linear
// solver/Block solves = MUMPS solves every block directly instead: the block structure's
// own quality. The
// preconditioner is rebuilt with every new Jacobian and kept while Newton reuses the
// Jacobian, as a factorization is.
#include "fsi_block_preconditioner.h"

#include <deal.II/lac/solver_control.h>
#include <deal.II/lac/solver_gmres.h>

namespace aortic
{
  // The pressure block's near-null space for the AMG: the functions 1, x, y (and z in 3D)
  // in the discontinuous pressure's basis, cell by cell (an L2 projection onto each cell's
  // P1disc, exact where the cell is affine), on this process's own pressure DoFs in order
  // of their indices: per mode, one value per DoF.
  namespace
  {
  template <int dim>
  std::vector<std::vector<double>>
  pressure_near_null_space(const DoFHandler<dim> &dof_handler, const Mapping<dim> &mapping,
                           const IndexSet &locally_owned_dofs)
  {
    const FiniteElement<dim> &fe = dof_handler.get_fe();
    const auto &triangulation = dof_handler.get_triangulation();
    const FEValuesExtractors::Scalar pressure(2 * dim);
    const QGauss<dim>                quadrature(fe.degree + 1);
    FEValues<dim> fe_values(mapping, fe, quadrature, update_values | update_quadrature_points |
                                                       update_JxW_values);
    // a centre, so that the modes' values are of the cells' size
    const Point<dim> centre = GridTools::compute_bounding_box(triangulation).center();
    std::map<types::global_dof_index, std::array<double, dim + 1>> values;
    std::vector<types::global_dof_index> dofs(fe.n_dofs_per_cell());
    std::vector<unsigned int>            local_p;
    for (unsigned int i = 0; i < fe.n_dofs_per_cell(); ++i)
      if (fe.system_to_component_index(i).first == 2 * dim)
        local_p.push_back(i);
    const unsigned int n = local_p.size();
    FullMatrix<double> M(n, n);
    FullMatrix<double> b(n, dim + 1), c(n, dim + 1);
    for (const auto &cell : dof_handler.active_cell_iterators())
      if (cell->is_locally_owned())
        {
          fe_values.reinit(cell);
          cell->get_dof_indices(dofs);
          M = 0.;
          b = 0.;
          for (unsigned int q = 0; q < quadrature.size(); ++q)
            {
              const Tensor<1, dim> x = fe_values.quadrature_point(q) - centre;
              for (unsigned int i = 0; i < n; ++i)
                {
                  const double phi_i = fe_values[pressure].value(local_p[i], q) * fe_values.JxW(q);
                  for (unsigned int j = 0; j < n; ++j)
                    M(i, j) += phi_i * fe_values[pressure].value(local_p[j], q);
                  b(i, 0) += phi_i;
                  for (unsigned int d = 0; d < dim; ++d)
                    b(i, 1 + d) += phi_i * x[d];
                }
            }
          M.gauss_jordan();
          M.mmult(c, b);
          for (unsigned int i = 0; i < n; ++i)
            for (unsigned int m = 0; m < dim + 1; ++m)
              values[dofs[local_p[i]]][m] = c(i, m);
        }
    std::vector<std::vector<double>> modes(dim + 1);
    for (const auto i : locally_owned_dofs)
      if (const auto it = values.find(i); it != values.end())
        for (unsigned int m = 0; m < dim + 1; ++m)
          modes[m].push_back(it->second[m]);
    return modes;
  }

  // Pressure coarse space = Q1: the prolongation P from the continuous Q1 pressures on the
  // same cells (columns, Q1 numbering) to the discontinuous pressure (rows, the pressure
  // block's numbering, index_in_block): per cell, the L2 projection of each Q1 shape
  // function onto the cell's pressure basis, so that P holds 1, x, y (z) exactly and
  // its range is the smooth pressures the discontinuous pressure's AMG misses.
  template <int dim>
  void
  pressure_prolongation(const DoFHandler<dim> &dof_handler, const Mapping<dim> &mapping,
                        const std::vector<types::global_dof_index> &index_in_block,
                        const IndexSet &owned_in_block, MPI_Comm comm,
                        TrilinosWrappers::SparseMatrix &P)
  {
    const FiniteElement<dim> &fe = dof_handler.get_fe();
    const auto &triangulation = dof_handler.get_triangulation();
    const FE_Q<dim>  fe_q(1);
    DoFHandler<dim>  q1(triangulation);
    q1.distribute_dofs(fe_q);
    const FEValuesExtractors::Scalar pressure(2 * dim);
    const QGauss<dim>                quadrature(fe.degree + 1);
    FEValues<dim> fe_values(mapping, fe, quadrature, update_values | update_JxW_values);
    FEValues<dim> q1_values(mapping, fe_q, quadrature, update_values);
    std::vector<unsigned int> local_p;
    for (unsigned int i = 0; i < fe.n_dofs_per_cell(); ++i)
      if (fe.system_to_component_index(i).first == 2 * dim)
        local_p.push_back(i);
    const unsigned int n = local_p.size(), m = fe_q.n_dofs_per_cell();
    std::vector<types::global_dof_index> dofs(fe.n_dofs_per_cell()), dofs_q(m);
    FullMatrix<double> M(n, n), b(n, m), c(n, m);
    TrilinosWrappers::SparsityPattern pattern(owned_in_block, q1.locally_owned_dofs(), comm);
    std::vector<std::pair<std::pair<types::global_dof_index, types::global_dof_index>, double>>
      entries;
    for (const auto &cell : dof_handler.active_cell_iterators())
      if (cell->is_locally_owned())
        {
          const typename DoFHandler<dim>::active_cell_iterator cell_q(&triangulation, cell->level(),
                                                                      cell->index(), &q1);
          fe_values.reinit(cell);
          q1_values.reinit(cell_q);
          cell->get_dof_indices(dofs);
          cell_q->get_dof_indices(dofs_q);
          M = 0.;
          b = 0.;
          for (unsigned int q = 0; q < quadrature.size(); ++q)
            for (unsigned int i = 0; i < n; ++i)
              {
                const double phi_i = fe_values[pressure].value(local_p[i], q) * fe_values.JxW(q);
                for (unsigned int j = 0; j < n; ++j)
                  M(i, j) += phi_i * fe_values[pressure].value(local_p[j], q);
                for (unsigned int j = 0; j < m; ++j)
                  b(i, j) += phi_i * q1_values.shape_value(j, q);
              }
          M.gauss_jordan();
          M.mmult(c, b);
          for (unsigned int i = 0; i < n; ++i)
            for (unsigned int j = 0; j < m; ++j)
              if (c(i, j) != 0.)
                {
                  const auto row = index_in_block[dofs[local_p[i]]];
                  pattern.add(row, dofs_q[j]);
                  entries.push_back({{row, dofs_q[j]}, c(i, j)});
                }
        }
    pattern.compress();
    P.reinit(pattern);
    for (const auto &[ij, value] : entries)
      P.set(ij.first, ij.second, value);
    P.compress(VectorOperation::insert);
  }
  } // namespace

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
        block_preconditioner->pressure_mode_values =
          pressure_near_null_space(dof_handler, mapping, locally_owned_dofs);
        block_preconditioner->direct_blocks = prm.linear_solver.block_solves == "MUMPS";
        block_preconditioner->least_squares_commutator =
          prm.linear_solver.pressure_schur == "LSC";
        block_preconditioner->pressure_cycles = prm.linear_solver.pressure_cycles;
        for (auto &inner : block_preconditioner->inner)
          inner = {prm.linear_solver.inner_tolerance, prm.linear_solver.inner_iterations, 0};
        block_preconditioner->coarse_correction = prm.linear_solver.pressure_coarse_space == "Q1";
        if (block_preconditioner->coarse_correction)
          pressure_prolongation(dof_handler, mapping, block_preconditioner->blocks.index_in_part,
                                block_preconditioner->blocks.owned[internal::BlockPreconditioner::P],
                                mpi_communicator, block_preconditioner->pressure_prolongation);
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
      {
        std::cout << "      FGMRES: " << control.last_step() << " iterations, |b - A x| / |b| = "
                  << control.last_value() / b_norm;
        const auto &inner = block_preconditioner->inner;
        if (inner[0].tolerance > 0.)
          std::cout << ", inner iterations of v, u, L: " << inner[0].iterations << ", "
                    << inner[1].iterations << ", " << inner[2].iterations;
        std::cout << std::endl;
      }
    for (auto &inner : block_preconditioner->inner)
      inner.iterations = 0;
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
