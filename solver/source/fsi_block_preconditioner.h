// The block preconditioner of the iterative linear solver (fsi_iterative.cc says what it
// does); FSIProblem owns one. Included by the sources that build or destroy it.
#pragma once

#include "fsi_internal.h"

#include <deal.II/lac/solver_control.h>
#include <deal.II/lac/solver_gmres.h>
#include <deal.II/lac/trilinos_precondition.h>
#include <deal.II/lac/trilinos_sparsity_pattern.h>

#include <EpetraExt_MatrixMatrix.h>
#include <Epetra_CrsMatrix.h>
#include <Epetra_Vector.h>

namespace aortic
{
  namespace internal
  {
    using TrilinosVector = TrilinosWrappers::MPI::Vector;

    // AORTIC_DEBUG: the resident memory of all processes at a stage of the setup [MB]
    inline void
    memory_note(const char *stage, MPI_Comm comm)
    {
      if (!getenv("AORTIC_DEBUG"))
        return;
      Utilities::System::MemoryStats memory;
      Utilities::System::get_memory_stats(memory);
      const double all = Utilities::MPI::sum(memory.VmRSS / 1024., comm);
      if (Utilities::MPI::this_mpi_process(comm) == 0)
        std::cout << "      memory " << stage << ": " << all << " MB" << std::endl;
    }

    // The indices of a matrix in N parts: per index its part and its index within the part
    // (in the order of the indices, so that each process owns a contiguous range of each
    // part), the sub-matrices, and vectors split into parts and joined again.
    template <unsigned int N>
    struct Partition
    {
      std::vector<unsigned char>           part_of;
      std::vector<types::global_dof_index> index_in_part;
      IndexSet                             owned[N];

      // parts: of every index (the same on every process); owned: this process's indices
      void
      number(const std::vector<unsigned char> &parts, const IndexSet &owned_indices)
      {
        part_of = parts;
        index_in_part.assign(parts.size(), 0);
        types::global_dof_index n[N] = {};
        for (types::global_dof_index i = 0; i < parts.size(); ++i)
          index_in_part[i] = n[parts[i]]++;
        for (unsigned int b = 0; b < N; ++b)
          {
            owned[b] = IndexSet(n[b]);
            std::vector<types::global_dof_index> mine;
            for (const auto i : owned_indices)
              if (parts[i] == b)
                mine.push_back(index_in_part[i]);
            owned[b].add_indices(mine.begin(), mine.end());
            owned[b].compress();
          }
      }

      // What split makes of a sub-matrix: nothing (it is left empty, its memory freed), its
      // values in the pattern it has, a new pattern and its values, or a new pattern of
      // its nonzero entries only (for a block zero on most of its pattern).
      enum class Make : unsigned char
      {
        none,
        values,
        pattern,
        nonzeros
      };

      // The N x N sub-matrices of A, each as make says.
      void
      split(const Epetra_CrsMatrix &A, TrilinosWrappers::SparseMatrix (&sub)[N][N],
            const Make (&make)[N][N], MPI_Comm comm) const
      {
        std::vector<TrilinosWrappers::SparsityPattern> patterns(N * N);
        bool                                           new_patterns = false;
        for (unsigned int b = 0; b < N; ++b)
          for (unsigned int c = 0; c < N; ++c)
            if (make[b][c] == Make::pattern || make[b][c] == Make::nonzeros)
              {
                patterns[N * b + c].reinit(owned[b], owned[c], comm);
                new_patterns = true;
              }
            else if (make[b][c] == Make::none)
              sub[b][c].clear();
        if (new_patterns)
          for_each_entry(A, [&](const auto row, const auto col, const double value) {
            const Make m = make[part_of[row]][part_of[col]];
            if (m == Make::pattern || (m == Make::nonzeros && value != 0.))
              patterns[N * part_of[row] + part_of[col]].add(index_in_part[row],
                                                            index_in_part[col]);
          });
        for (unsigned int b = 0; b < N; ++b)
          for (unsigned int c = 0; c < N; ++c)
            if (make[b][c] == Make::pattern || make[b][c] == Make::nonzeros)
              {
                patterns[N * b + c].compress();
                sub[b][c].reinit(patterns[N * b + c]);
              }
            else if (make[b][c] == Make::values)
              sub[b][c] = 0;
        for_each_entry(A, [&](const auto row, const auto col, const double value) {
          const Make m = make[part_of[row]][part_of[col]];
          if (m != Make::none && (m != Make::nonzeros || value != 0.))
            sub[part_of[row]][part_of[col]].set(index_in_part[row], index_in_part[col], value);
        });
        for (unsigned int b = 0; b < N; ++b)
          for (unsigned int c = 0; c < N; ++c)
            if (make[b][c] != Make::none)
              sub[b][c].compress(VectorOperation::insert);
      }

      void
      scatter(const TrilinosVector &x, TrilinosVector (&parts)[N]) const
      {
        for (const auto i : x.locally_owned_elements())
          parts[part_of[i]][index_in_part[i]] = x[i];
        for (auto &p : parts)
          p.compress(VectorOperation::insert);
      }

      void
      gather(const TrilinosVector (&parts)[N], TrilinosVector &x) const
      {
        for (const auto i : x.locally_owned_elements())
          x[i] = parts[part_of[i]][index_in_part[i]];
        x.compress(VectorOperation::insert);
      }

      template <typename F>
      static void
      for_each_entry(const Epetra_CrsMatrix &A, const F &f)
      {
        for (int local_row = 0; local_row < A.NumMyRows(); ++local_row)
          {
            int     n       = 0;
            double *values  = nullptr;
            int    *columns = nullptr;
            A.ExtractMyRowView(local_row, n, values, columns);
            const auto row = static_cast<types::global_dof_index>(A.GRID(local_row));
            for (int k = 0; k < n; ++k)
              f(row, static_cast<types::global_dof_index>(A.GCID(columns[k])), values[k]);
          }
      }
    };

    // An Epetra matrix as an operator of deal.II's solvers.
    struct EpetraOperator
    {
      const Epetra_RowMatrix &A;
      void
      vmult(TrilinosVector &dst, const TrilinosVector &src) const
      {
        A.Multiply(false, src.trilinos_vector(), dst.trilinos_vector());
      }
    };

    // Inner iterations (Linear solver/Inner tolerance > 0): dst ~ A^-1 src by GMRES, right-
    // preconditioned by M so that it stops on the true residual, |src - A dst| <= tolerance
    // |src|, or after max_iterations with what it reached (an application of a
    // preconditioner need not converge; GMRES never makes its residual larger than src's).
    // Its count.
    template <typename Operator, typename Preconditioner>
    unsigned int
    inner_solve(const Operator &A, const Preconditioner &M, TrilinosVector &dst,
                const TrilinosVector &src, const double tolerance,
                const unsigned int max_iterations)
    {
      SolverControl control(max_iterations, tolerance * src.l2_norm(), false, false);
      SolverGMRES<TrilinosVector> gmres(
        control, typename SolverGMRES<TrilinosVector>::AdditionalData(max_iterations + 2, true));
      dst = 0.;
      try
        {
          gmres.solve(A, dst, src, M);
        }
      catch (const SolverControl::NoConvergence &)
        {
        }
      return control.last_step();
    }

    // What Linear solver/Inner tolerance and Inner iterations ask of the AMG blocks, and
    // the inner iterations they took (for AORTIC_DEBUG).
    struct InnerSolves
    {
      double                tolerance      = 0.; // 0: one application, no inner iterations
      unsigned int          max_iterations = 0;
      mutable unsigned long iterations     = 0;
    };

    // One block's approximate inverse: an AMG V-cycle (or GMRES with it, InnerSolves), or a
    // direct solve (MUMPS).
    struct BlockInverse
    {
      TrilinosWrappers::PreconditionAMG             amg;
      mutable std::unique_ptr<Epetra_LinearProblem> problem;
      mutable std::unique_ptr<Amesos_BaseSolver>    direct;
      bool                                          exact = false;
      const Epetra_RowMatrix                       *matrix = nullptr;
      const InnerSolves                            *inner  = nullptr;

      // before the matrix it was built for goes
      void
      clear()
      {
        amg.clear();
        direct.reset();
        problem.reset();
      }

      void
      initialize(const Epetra_RowMatrix &A, const TrilinosWrappers::PreconditionAMG::AdditionalData &data,
                 bool exact_in, const std::vector<std::vector<double>> *mode_values = nullptr)
      {
        exact  = exact_in;
        matrix = &A;
        // mode_values: the near-null space's values in place of the first of
        // data.constant_modes's 0/1 modes (its count sets ML's DoFs per node; the same owned
        // DoFs)
        if (!exact && mode_values)
          {
            Teuchos::ParameterList              list;
            std::unique_ptr<Epetra_MultiVector> modes;
            data.set_parameters(list, modes, A);
            for (unsigned int m = 0; m < mode_values->size(); ++m)
              for (int k = 0; k < modes->MyLength(); ++k)
                (*modes)[m][k] = (*mode_values)[m][k];
            return amg.initialize(A, list);
          }
        if (!exact)
          return amg.initialize(A, data);
        direct.reset();
        problem = std::make_unique<Epetra_LinearProblem>();
        problem->SetOperator(const_cast<Epetra_RowMatrix *>(&A));
        Amesos factory;
        direct.reset(factory.Create("Amesos_Mumps", *problem));
        direct->SymbolicFactorization();
        direct->NumericFactorization();
      }
      void
      vmult(TrilinosVector &dst, const TrilinosVector &src) const
      {
        if (!exact && inner && inner->tolerance > 0.)
          {
            inner->iterations += inner_solve(EpetraOperator{*matrix}, amg, dst, src,
                                             inner->tolerance, inner->max_iterations);
            return;
          }
        if (!exact)
          return amg.vmult(dst, src);
        Epetra_Vector &x = *dst.trilinos_vector()(0);
        Epetra_Vector  b(*src.trilinos_vector()(0));
        problem->SetLHS(&x);
        problem->SetRHS(&b);
        direct->Solve();
      }
    };

    // The approximate inverse of a vector block (the velocity's Schur complement S_v, the
    // displacement's A_uu) with its DoFs in two parts: the wall's (those of solid cells)
    // and the lumen's (the rest).
    // - In S_v the wall is a thin shell whose bending modes have an energy ~ thickness^3:
    //   they are a near-null space an aggregation AMG with translations does not represent
    //   (AMG on the whole S_v leaves its residual where it was).
    // - In A_uu the wall's rows are its kinematics M / dt, the lumen's the mesh motion's
    //   stiffness, orders of magnitude apart.
    // A wall's factorization grows like that of a surface mesh. So: one block Gauss-Seidel
    // sweep wall, lumen, wall, the wall's block by MUMPS and the lumen's by an AMG V-cycle.
    // (GMRES on the block around the sweep, to 1e-2, was tried: the outer iterations do not
    // drop, each costs twice.) Every DoF in the wall (Block solves = MUMPS): one direct
    // solve of the block.
    struct WallLumenInverse
    {
      static constexpr unsigned int W = 0, L = 1;
      Partition<2>                  partition;
      TrilinosWrappers::SparseMatrix S[2][2];
      BlockInverse                  wall, lumen;
      bool                          present[2] = {false, false};
      std::vector<unsigned char>    parts; // of each DoF of the block: W or L
      mutable TrilinosVector        r[2], x[2], t[2];
      void
      clear()
      {
        wall.clear();
        lumen.clear();
        for (auto &row : S)
          for (auto &block : row)
            block.clear();
      }

      // The parts of A_in (its own matrix then no longer needed); in_wall: of every DoF
      // of the block (block numbering).
      void
      split(const Epetra_CrsMatrix &A_in, const std::vector<unsigned char> &in_wall,
            const IndexSet &owned, MPI_Comm comm)
      {
        using Make = typename Partition<2>::Make;
        clear();
        parts.resize(in_wall.size());
        for (std::size_t i = 0; i < parts.size(); ++i)
          parts[i] = in_wall[i] ? W : L;
        partition.number(parts, owned);
        partition.split(A_in, S, {{Make::pattern, Make::pattern}, {Make::pattern, Make::pattern}},
                        comm);
        for (unsigned int b = 0; b < 2; ++b)
          {
            present[b] = partition.owned[b].size() > 0;
            for (auto *v : {&r[b], &x[b], &t[b]})
              v->reinit(partition.owned[b], comm);
          }
      }

      // The wall's factorization and the lumen's AMG, after split. components: each DoF's
      // component, for the lumen's translations.
      void
      build(const std::vector<unsigned char> &components, const unsigned int dim,
            const IndexSet &owned, TrilinosWrappers::PreconditionAMG::AdditionalData data,
            const InnerSolves *inner_solves)
      {
        lumen.inner = inner_solves;
        if (present[W])
          wall.initialize(S[W][W].trilinos_matrix(), data, true);
        memory_note("  the wall's factorization", S[W][W].get_mpi_communicator());
        if (present[L])
          {
            data.constant_modes.assign(dim, std::vector<bool>(partition.owned[L].n_elements()));
            std::size_t k = 0;
            for (const auto i : owned)
              if (parts[i] == L)
                data.constant_modes[components[i] % dim][k++] = true;
            lumen.initialize(S[L][L].trilinos_matrix(), data, false);
          }
      }

      // dst = the sweep applied to src. (With Inner tolerance, GMRES is on the lumen's
      // block inside the sweep. GMRES on the whole block with the sweep as its
      // preconditioner, to 1e-4, took 28.4 FGMRES iterations per Newton iteration on the
      // physiological scene's level 1 against 17.0: the wall's rows, orders of magnitude
      // larger, then set the residual the tolerance judges.)
      void
      vmult(TrilinosVector &dst, const TrilinosVector &src) const
      {
        partition.scatter(src, r);
        if (present[W])
          wall.vmult(x[W], r[W]);
        if (present[L])
          {
            t[L] = r[L];
            if (present[W])
              {
                S[L][W].vmult(x[L], x[W]);
                t[L] -= x[L];
              }
            lumen.vmult(x[L], t[L]);
            if (present[W])
              {
                S[W][L].vmult(t[W], x[L]);
                t[W].sadd(-1., 1., r[W]);
                wall.vmult(x[W], t[W]);
              }
          }
        partition.gather(x, dst);
      }
    };

    struct BlockPreconditioner
    {
      static constexpr unsigned int V = 0, U = 1, P = 2;
      MPI_Comm                      comm;
      unsigned int                  dim = 0;
      // the blocks v, u, p of the DoFs
      Partition<3>                  blocks;
      // each velocity and displacement DoF's component (block numbering), for the AMG's
      // translations
      std::vector<unsigned char>     components_in_block[2];
      // the pressure block's near-null space, one mode per shape function of a cell (owned
      // DoFs, in order): ML then aggregates whole cells, with the constant pressure (the
      // first mode) in every aggregate
      std::vector<std::vector<bool>> pressure_modes;
      TrilinosWrappers::SparseMatrix block[3][3];
      // Pi: each displacement DoF (row) to the velocity DoF of its support point and
      // component (column), block numbering
      TrilinosWrappers::SparseMatrix velocity_of_displacement;
      // S_p; S_v is block[V][V] (A_vv made S_v in place), kept after the setup for LSC only
      std::unique_ptr<Epetra_CrsMatrix> S_p;
      BlockInverse                      inverse_p;
      WallLumenInverse                  inverse_v, inverse_u;
      mutable TrilinosVector            r[3], y[3], t[3];
      // LSC's work vectors: two of the pressure, two of the velocity
      mutable TrilinosVector            lsc_p[2], lsc_v[2];
      // 1 / diag(S_v): SIMPLE's and LSC's scaling Q^-1 of the velocity
      TrilinosVector                    D_v;
      // the pressure's near-null space, per mode one value per owned pressure DoF in order
      std::vector<std::vector<double>>  pressure_mode_values;
      // Pressure coarse space = Q1: P, each continuous Q1 pressure (column) in each cell's
      // pressure basis (rows, block numbering), the coarse operator P^T L P and its AMG,
      // work vectors of the pressure (two) and of Q1 (two)
      TrilinosWrappers::SparseMatrix    pressure_prolongation;
      std::unique_ptr<Epetra_CrsMatrix> coarse_p;
      BlockInverse                      inverse_coarse_p;
      mutable TrilinosVector            two_level_p[2], two_level_q[2];
      bool                              coarse_correction = false;
      bool                              direct_blocks = false; // MUMPS on each block
      bool                              least_squares_commutator = false; // LSC, not SIMPLE
      unsigned int                      pressure_cycles = 1; // AMG V-cycles per S_p^-1
      // of the lumen's velocity and displacement and of L, each with its own count
      InnerSolves                       inner[3];
      bool                              have_patterns = false;

      // The blocks' numbering and the owned ranges from the DoFs' components, and the
      // displacement-velocity pairs.
      void
      number(const std::vector<unsigned char> &block_of, const std::vector<unsigned char> &components,
             const std::vector<types::global_dof_index> &velocity_partner,
             const std::vector<unsigned char> &pressure_shape,
             const unsigned int pressure_shapes, const unsigned int dim_in,
             const IndexSet &owned_dofs, MPI_Comm c)
      {
        comm = c;
        dim  = dim_in;
        blocks.number(block_of, owned_dofs);
        for (unsigned int b = 0; b < 3; ++b)
          for (auto *v : {&r[b], &y[b], &t[b]})
            v->reinit(blocks.owned[b], comm);
        for (unsigned int k = 0; k < 2; ++k)
          {
            lsc_p[k].reinit(blocks.owned[P], comm);
            lsc_v[k].reinit(blocks.owned[V], comm);
          }
        pressure_modes.assign(pressure_shapes, std::vector<bool>());
        for (const auto i : owned_dofs)
          if (block_of[i] == P)
            for (unsigned int j = 0; j < pressure_shapes; ++j)
              pressure_modes[j].push_back(pressure_shape[i] == j);
        for (const unsigned int b : {V, U})
          components_in_block[b].assign(blocks.owned[b].size(), 0);
        for (types::global_dof_index i = 0; i < block_of.size(); ++i)
          if (block_of[i] != P)
            components_in_block[block_of[i]][blocks.index_in_part[i]] = components[i];
        TrilinosWrappers::SparsityPattern pattern(blocks.owned[U], blocks.owned[V], comm);
        for (const auto i : owned_dofs)
          if (block_of[i] == U)
            pattern.add(blocks.index_in_part[i], blocks.index_in_part[velocity_partner[i]]);
        pattern.compress();
        velocity_of_displacement.reinit(pattern);
        for (const auto i : owned_dofs)
          if (block_of[i] == U)
            velocity_of_displacement.set(blocks.index_in_part[i],
                                         blocks.index_in_part[velocity_partner[i]], 1.);
        velocity_of_displacement.compress(VectorOperation::insert);
        have_patterns = false;
      }

      // S = A - B diag(d) C, as a new matrix with the union of the patterns.
      static std::unique_ptr<Epetra_CrsMatrix>
      schur(const TrilinosWrappers::SparseMatrix &A, const TrilinosWrappers::SparseMatrix &B,
            const TrilinosVector &d, const TrilinosWrappers::SparseMatrix &C)
      {
        TrilinosWrappers::SparseMatrix BdC;
        B.mmult(BdC, C, d);
        return difference(A.trilinos_matrix(), BdC.trilinos_matrix());
      }

      // A - M, as a new matrix with the union of the patterns.
      static std::unique_ptr<Epetra_CrsMatrix>
      difference(const Epetra_CrsMatrix &A, const Epetra_CrsMatrix &M)
      {
        Epetra_CrsMatrix *S = nullptr;
        AssertThrow(EpetraExt::MatrixMatrix::Add(A, false, 1.0, M, false, -1.0, S) == 0,
                    ExcMessage("the Schur complement's sum failed"));
        std::unique_ptr<Epetra_CrsMatrix> result(S);
        result->FillComplete(A.DomainMap(), A.RangeMap());
        return result;
      }

      // A -= B diag(d) C, in A's pattern where it holds that of B diag(d) C (A_vv holds
      // that of A_vu diag(e) Pi: a displacement DoF's velocity partner has its support and
      // cells), else in the union of the two (a new matrix).
      static void
      subtract_product(TrilinosWrappers::SparseMatrix &A, const TrilinosWrappers::SparseMatrix &B,
                       const TrilinosVector &d, const TrilinosWrappers::SparseMatrix &C)
      {
        TrilinosWrappers::SparseMatrix BdC;
        B.mmult(BdC, C, d);
        const Epetra_CrsMatrix &a = A.trilinos_matrix(), &bdc = BdC.trilinos_matrix();
        bool                    contained = true;
        for (int row = 0; row < bdc.NumMyRows() && contained; ++row)
          {
            int     n = 0, n_a = 0;
            double *values = nullptr, *values_a = nullptr;
            int    *columns = nullptr, *columns_a = nullptr;
            bdc.ExtractMyRowView(row, n, values, columns);
            a.ExtractMyRowView(a.LRID(bdc.GRID(row)), n_a, values_a, columns_a);
            for (int k = 0; k < n && contained; ++k)
              {
                const int column = a.LCID(bdc.GCID(columns[k]));
                // (a filled Epetra matrix's row is sorted)
                contained = column >= 0 && std::binary_search(columns_a, columns_a + n_a, column);
              }
          }
        if (Utilities::MPI::min(contained ? 1 : 0, A.get_mpi_communicator()) == 1)
          return A.add(-1., BdC);
        memory_note("S_v in a pattern of its own", A.get_mpi_communicator());
        A.reinit(*difference(a, bdc));
      }

      // 1 / the diagonal of a block (1 where it vanishes: rows without that unknown).
      static TrilinosVector
      inverse_diagonal(const Epetra_CrsMatrix &A, const IndexSet &owned, MPI_Comm comm)
      {
        Epetra_Vector diagonal(A.RowMap());
        A.ExtractDiagonalCopy(diagonal);
        TrilinosVector d(owned, comm);
        for (int i = 0; i < diagonal.MyLength(); ++i)
          d.trilinos_vector()[0][i] = diagonal[i] != 0. ? 1. / diagonal[i] : 1.;
        return d;
      }

      // Per displacement row, e = (row sum of A_uv) / (row sum of A_uu). Where the row is
      // the solid's kinematics M u / dt - theta M v (plus, on the interface, the mesh
      // motion's stiffness, whose rows sum to 0), A_uu^-1 A_uv = -theta dt I exactly and e
      // = -theta dt, whatever the mass matrix; 0 where the row has no velocity (the
      // fluid's mesh motion, fixed displacements).
      TrilinosVector
      kinematic_factor() const
      {
        TrilinosVector ones_v(blocks.owned[V], comm), ones_u(blocks.owned[U], comm),
          uv(blocks.owned[U], comm), uu(blocks.owned[U], comm);
        ones_v = 1.;
        ones_u = 1.;
        block[U][V].vmult(uv, ones_v);
        block[U][U].vmult(uu, ones_u);
        for (unsigned int k = 0; k < uv.locally_owned_size(); ++k)
          {
            double &a = uv.trilinos_vector()[0][k];
            const double b = uu.trilinos_vector()[0][k];
            a = a != 0. && b != 0. ? a / b : 0.;
          }
        return uv;
      }

      // J: the Jacobian; in_wall: per DoF, whether it is a velocity or displacement DoF of
      // a solid cell (the same on every process)
      void
      initialize(const TrilinosWrappers::SparseMatrix &J, const std::vector<unsigned char> &in_wall)
      {
        // What the last setup built goes first, so that it does not add to the new one's
        // peak.
        inverse_p.clear();
        inverse_u.clear();
        inverse_v.clear();
        inverse_coarse_p.clear();
        coarse_p.reset();
        S_p.reset();
        memory_note("before the preconditioner", comm);
        if (getenv("AORTIC_DEBUG") && Utilities::MPI::this_mpi_process(comm) == 0)
          std::cout << "      the Jacobian: " << J.n_nonzero_elements() << " entries, "
                    << J.memory_consumption() / 1e6 << " MB on process 0" << std::endl;
        // The blocks vmult uses keep their patterns from one setup to the next. A_vv (made
        // S_v) and A_uu are needed here only, for the wall's and the lumen's parts, so they
        // are made anew and freed after use (SIMPLE's A_pp likewise, in S_p only; LSC
        // keeps S_v and A_pp). A_uv is the kinematics' -theta M in the wall and zero in the
        // lumen: its nonzeros only. The sweep does not use A_up (the mesh motion and the
        // kinematics have no pressure).
        using Make        = Partition<3>::Make;
        const Make kept   = have_patterns ? Make::values : Make::pattern;
        const Make lsc    = least_squares_commutator ? kept : Make::pattern;
        blocks.split(J.trilinos_matrix(), block,
                     {{lsc, kept, kept}, {Make::nonzeros, Make::pattern, Make::none},
                      {kept, kept, lsc}},
                     comm);
        have_patterns = true;
        memory_note("blocks", comm);
        // u eliminated through the kinematic rows: S_v = A_vv - A_vu diag(e) Pi, the
        // solid's mass / dt plus theta dt times its stiffness A_vu, the fluid's A_vv
        subtract_product(block[V][V], block[V][U], kinematic_factor(), velocity_of_displacement);
        const Epetra_CrsMatrix &S_v = block[V][V].trilinos_matrix();
        D_v = inverse_diagonal(S_v, blocks.owned[V], comm);
        S_p = schur(block[P][P], block[P][V], D_v, block[V][P]);
        if (!least_squares_commutator)
          block[P][P].clear();
        memory_note("S_v, S_p", comm);
        // Each block's wall and lumen parts, their source freed (S_v is LSC's still) before
        // the factorizations and hierarchies are built
        for (const unsigned int b : {V, U})
          {
            // MUMPS blocks: all in the wall
            std::vector<unsigned char> wall(blocks.owned[b].size(), 1);
            if (!direct_blocks)
              for (types::global_dof_index i = 0; i < in_wall.size(); ++i)
                if (blocks.part_of[i] == b)
                  wall[blocks.index_in_part[i]] = in_wall[i];
            (b == V ? inverse_v : inverse_u)
              .split(b == V ? S_v : block[U][U].trilinos_matrix(), wall, blocks.owned[b], comm);
          }
        block[U][U].clear();
        if (!least_squares_commutator)
          block[V][V].clear();
        memory_note("wall and lumen parts", comm);
        // Velocity and displacement: vector-valued, convection and ALE terms make them
        // non-symmetric; the pressure's Schur complement is a (negative) diffusion of the
        // discontinuous pressure.
        TrilinosWrappers::PreconditionAMG::AdditionalData vector_data;
        vector_data.elliptic              = false;
        vector_data.n_cycles              = 1;
        vector_data.smoother_sweeps       = 2;
        vector_data.aggregation_threshold = 0.02;
        for (const unsigned int b : {V, U})
          {
            WallLumenInverse &inverse = b == V ? inverse_v : inverse_u;
            auto data = vector_data;
            // the mesh motion's stiffness varies by orders of magnitude with the cell size
            // (Mesh motion/Cell size stiffening): 4 sweeps halve the iterations on level 1
            if (b == U)
              data.smoother_sweeps = 4;
            // The lumen's S_v is not symmetric (convection, SUPG): a Chebyshev smoother,
            // made for a symmetric spectrum, loses to symmetric Gauss-Seidel (physiological
            // scene at peak systole, levels 0 and 1: 31.1 and 47.4 FGMRES iterations per
            // Newton step against 25.3 and 37.5; with LSC, more Chebyshev sweeps or
            // V-cycles made it worse)
            // Smoothed aggregation as for an elliptic block (ML's SA), not its variant for
            // non-symmetric ones (NSSA, whose restriction minimises an energy): on the
            // physiological scene's level 3 at peak systole GMRES with NSSA's V-cycle
            // gained no digit in 100 iterations, and FGMRES diverged; with SA it converges, 52, 51, 44 FGMRES iterations in the first
            // Newton iterations. On levels 0-2: 16.3, 19.4, 27.9 per Newton iteration
            // against 17.8, 20.5, 28.0, each V-cycle dearer (a level-2 step 47 s against 33
            // s).
            if (b == V)
              {
                data.smoother_type = "symmetric Gauss-Seidel";
                data.elliptic      = true;
              }
            inverse.build(components_in_block[b], dim, blocks.owned[b], data,
                          direct_blocks ? nullptr : &inner[b]);
            memory_note(b == V ? "inverse of S_v" : "inverse of A_uu", comm);
          }
        // The pressure's Schur complement is a diffusion (negative definite, its diagonal
        // too, so that the smoother's D^-1 S_p is positive): smoothed aggregation with
        // Chebyshev smoothing. Its near-null space, one mode per shape function of a cell
        // so that ML aggregates whole cells: the default, ones on every DoF, is not a
        // constant for the discontinuous P1's linear shape functions (about 280 FGMRES
        // iterations per Newton step on the 2D case's level 1); the constant alone (1 on
        // each cell's constant shape function) gives 169 but NaN in 3D, where ML forms
        // aggregates of linear shape functions only; 1 on each shape function, 171; with
        // Chebyshev and 4 sweeps here and 4 sweeps on the mesh motion, 98. The global
        // functions 1, x, y (z) in each cell's basis (pressure_mode_values), which give an
        // aggregate the linear functions over it, not a sawtooth of its cells' own: 23.2
        // and 32.8 against 25.3 and 37.5 at peak systole on levels 0 and 1. (A pressure of
        // higher degree keeps 1 on its further shape functions as further modes.)
        TrilinosWrappers::PreconditionAMG::AdditionalData scalar_data = vector_data;
        scalar_data.constant_modes  = pressure_modes;
        scalar_data.elliptic        = true;
        scalar_data.smoother_sweeps = 4;
        scalar_data.n_cycles        = pressure_cycles;
        inverse_p.initialize(*S_p, scalar_data, direct_blocks, &pressure_mode_values);
        memory_note("inverse of S_p", comm);
        if (coarse_correction && !direct_blocks)
          {
            // P^T L P: the continuous pressures' diffusion in the lumen (and the pinned
            // pressure's mass in the wall, fsi_iterative.cc says why P spans both), on
            // which smoothed aggregation with its default near-null space, the constant,
            // is at home
            const Epetra_CrsMatrix &P_e = pressure_prolongation.trilinos_matrix();
            Epetra_CrsMatrix        LP(Copy, S_p->RowMap(), 0);
            AssertThrow(EpetraExt::MatrixMatrix::Multiply(*S_p, false, P_e, false, LP) == 0,
                        ExcMessage("the product L P failed"));
            coarse_p = std::make_unique<Epetra_CrsMatrix>(Copy, P_e.DomainMap(), 0);
            AssertThrow(EpetraExt::MatrixMatrix::Multiply(P_e, true, LP, false, *coarse_p) == 0,
                        ExcMessage("the product P^T L P failed"));
            TrilinosWrappers::PreconditionAMG::AdditionalData coarse_data = vector_data;
            coarse_data.elliptic = true;
            inverse_coarse_p.initialize(*coarse_p, coarse_data, false);
            for (auto &v : two_level_p)
              v.reinit(blocks.owned[P], comm);
            for (auto &v : two_level_q)
              v.reinit(pressure_prolongation.locally_owned_domain_indices(), comm);
          }
      }

      // y = L^-1 x approximately: GMRES on L with the AMG below (InnerSolves), or that AMG
      // alone
      void
      apply_inverse_L(TrilinosVector &y, const TrilinosVector &x) const
      {
        const InnerSolves &inner_L = inner[P];
        if (direct_blocks || inner_L.tolerance == 0.)
          return apply_amg_of_L(y, x);
        struct
        {
          const BlockPreconditioner *self;
          void
          vmult(TrilinosVector &dst, const TrilinosVector &src) const
          {
            self->apply_amg_of_L(dst, src);
          }
        } amg_of_L{this};
        inner_L.iterations += inner_solve(EpetraOperator{*S_p}, amg_of_L, y, x, inner_L.tolerance,
                                          inner_L.max_iterations);
      }

      // y = L^-1 x approximately: the AMG of L (Pressure V-cycles), or with Pressure coarse
      // space = Q1 that AMG, a correction from the continuous pressures, and that AMG again
      // (symmetric, as L is)
      void
      apply_amg_of_L(TrilinosVector &y, const TrilinosVector &x) const
      {
        inverse_p.vmult(y, x);
        if (!coarse_p)
          return;
        TrilinosVector &r = two_level_p[0], &c = two_level_p[1];
        TrilinosVector &r_q = two_level_q[0], &c_q = two_level_q[1];
        S_p->Multiply(false, y.trilinos_vector(), r.trilinos_vector());
        r.sadd(-1., 1., x);
        pressure_prolongation.Tvmult(r_q, r);
        inverse_coarse_p.vmult(c_q, r_q);
        pressure_prolongation.vmult(c, c_q);
        y += c;
        S_p->Multiply(false, y.trilinos_vector(), r.trilinos_vector());
        r.sadd(-1., 1., x);
        inverse_p.vmult(c, r);
        y += c;
      }

      // y = S_p^-1 x approximately: SIMPLE's L^-1, L = A_pp - A_pv Q^-1 A_vp, or the least-
      // squares commutator's L^-1 X L^-1, X = A_pp - A_pv Q^-1 S_v Q^-1 A_vp (fsi_iterative.cc)
      void
      apply_inverse_pressure_schur(TrilinosVector &y, const TrilinosVector &x) const
      {
        if (!least_squares_commutator)
          return apply_inverse_L(y, x);
        TrilinosVector &z = lsc_p[0], &w = lsc_p[1], &a = lsc_v[0], &b = lsc_v[1];
        apply_inverse_L(z, x);
        block[V][P].vmult(a, z);
        a.scale(D_v);
        S_v_vmult(b, a);
        b.scale(D_v);
        block[P][V].vmult(w, b);
        block[P][P].vmult(y, z);
        w.sadd(-1., 1., y);
        apply_inverse_L(y, w);
      }

      // dst = S_v src
      void
      S_v_vmult(TrilinosVector &dst, const TrilinosVector &src) const
      {
        block[V][V].vmult(dst, src);
      }

      // dst = P^-1 src (the sweep of fsi_iterative.cc's comment), on the Jacobian's owned
      // DoFs.
      void
      vmult(TrilinosVector &dst, const TrilinosVector &src) const
      {
        blocks.scatter(src, r);
        // u* from the displacement rows, then its effect taken from the others
        inverse_u.vmult(y[U], r[U]);
        block[V][U].vmult(t[V], y[U]);
        r[V] -= t[V];
        block[P][U].vmult(t[P], y[U]);
        r[P] -= t[P];
        // the velocity-pressure saddle point, SIMPLE-wise
        inverse_v.vmult(y[V], r[V]);
        block[P][V].vmult(t[P], y[V]);
        t[P].sadd(-1., 1., r[P]);
        apply_inverse_pressure_schur(y[P], t[P]);
        block[V][P].vmult(t[V], y[P]);
        t[V].sadd(-1., 1., r[V]);
        inverse_v.vmult(y[V], t[V]);
        // u again, now with the velocity
        block[U][V].vmult(t[U], y[V]);
        // r[U] was used for u* only: it is the displacement rows' right-hand side still
        t[U].sadd(-1., 1., r[U]);
        inverse_u.vmult(y[U], t[U]);
        blocks.gather(y, dst);
      }
    };
  } // namespace internal
} // namespace aortic
