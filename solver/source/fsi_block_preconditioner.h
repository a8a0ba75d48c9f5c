// The block preconditioner of the iterative linear solver (fsi_iterative.cc says what it
// does); FSIProblem owns one. Included by the sources that build or destroy it.
#pragma once

#include "fsi_internal.h"

#include <deal.II/lac/trilinos_precondition.h>
#include <deal.II/lac/trilinos_sparsity_pattern.h>

#include <EpetraExt_MatrixMatrix.h>
#include <Epetra_CrsMatrix.h>
#include <Epetra_Vector.h>

namespace aortic
{
  namespace internal
  {
    // One block's approximate inverse: an AMG V-cycle, or a direct solve (Linear
    // solver/Block solves = MUMPS: the block structure's own quality, apart from the
    // multigrid's).
    struct BlockInverse
    {
      TrilinosWrappers::PreconditionAMG          amg;
      mutable std::unique_ptr<Epetra_LinearProblem> problem;
      mutable std::unique_ptr<Amesos_BaseSolver>    direct;
      bool                                       exact = false;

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
                 bool exact_in)
      {
        exact = exact_in;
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
      vmult(TrilinosWrappers::MPI::Vector &dst, const TrilinosWrappers::MPI::Vector &src) const
      {
        if (!exact)
          return amg.vmult(dst, src);
        Epetra_Vector &x = *dst.trilinos_vector()(0);
        Epetra_Vector  b(*src.trilinos_vector()(0));
        problem->SetLHS(&x);
        problem->SetRHS(&b);
        direct->Solve();
      }
    };

    struct BlockPreconditioner
    {
      static constexpr unsigned int V = 0, U = 1, P = 2;
      MPI_Comm                      comm;
      // per DoF: its block and its index in the block (the blocks' own global numbering,
      // in the order of the DoFs, so that each process owns a contiguous range of each)
      std::vector<unsigned char>           block_of;
      std::vector<types::global_dof_index> index_in_block;
      IndexSet                             owned[3];
      // the near-null space of the vector blocks for the AMG: per component of the block,
      // a 1 on each of its DoFs this process owns (in the block's local order), as the
      // translations of a vector Laplacian or of elasticity
      std::vector<std::vector<bool>>       constant_modes[3];
      TrilinosWrappers::SparseMatrix       block[3][3];
      std::unique_ptr<Epetra_CrsMatrix>    S_v, S_p;
      BlockInverse                         amg_u, amg_v, amg_p;
      mutable TrilinosWrappers::MPI::Vector r[3], y[3], t[3];
      bool                                  direct_blocks = false; // MUMPS on each block
      bool                                  have_patterns = false;

      // The blocks' numbering and the owned ranges from the DoFs' components.
      void
      number(const std::vector<unsigned char> &blocks, const std::vector<unsigned char> &components,
             const unsigned int dim, const IndexSet &owned_dofs, MPI_Comm c)
      {
        comm     = c;
        block_of = blocks;
        index_in_block.assign(blocks.size(), 0);
        types::global_dof_index n[3] = {0, 0, 0};
        for (types::global_dof_index i = 0; i < blocks.size(); ++i)
          index_in_block[i] = n[blocks[i]]++;
        for (unsigned int b = 0; b < 3; ++b)
          {
            owned[b] = IndexSet(n[b]);
            std::vector<types::global_dof_index> mine;
            for (const auto i : owned_dofs)
              if (blocks[i] == b)
                mine.push_back(index_in_block[i]);
            owned[b].add_indices(mine.begin(), mine.end());
            owned[b].compress();
            const unsigned int n_components = b == P ? 1 : dim;
            constant_modes[b].assign(n_components, std::vector<bool>(mine.size(), false));
            std::size_t k = 0;
            for (const auto i : owned_dofs)
              if (blocks[i] == b)
                constant_modes[b][components[i] % n_components][k++] = true;
            for (auto *v : {&r[b], &y[b], &t[b]})
              v->reinit(owned[b], comm);
          }
        have_patterns = false;
      }

      // The nine blocks of J, their patterns from J's on the first call.
      void
      extract(const TrilinosWrappers::SparseMatrix &J)
      {
        const Epetra_CrsMatrix &A = J.trilinos_matrix();
        if (!have_patterns)
          {
            std::vector<TrilinosWrappers::SparsityPattern> patterns(9);
            for (unsigned int b = 0; b < 3; ++b)
              for (unsigned int c = 0; c < 3; ++c)
                patterns[3 * b + c].reinit(owned[b], owned[c], comm);
            for_each_entry(A, [&](const auto row, const auto col, double) {
              patterns[3 * block_of[row] + block_of[col]].add(index_in_block[row],
                                                              index_in_block[col]);
            });
            for (unsigned int b = 0; b < 3; ++b)
              for (unsigned int c = 0; c < 3; ++c)
                {
                  patterns[3 * b + c].compress();
                  block[b][c].reinit(patterns[3 * b + c]);
                }
            have_patterns = true;
          }
        for (unsigned int b = 0; b < 3; ++b)
          for (unsigned int c = 0; c < 3; ++c)
            block[b][c] = 0;
        for_each_entry(A, [&](const auto row, const auto col, const double value) {
          block[block_of[row]][block_of[col]].set(index_in_block[row], index_in_block[col], value);
        });
        for (unsigned int b = 0; b < 3; ++b)
          for (unsigned int c = 0; c < 3; ++c)
            block[b][c].compress(VectorOperation::insert);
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

      // S = A - B diag(d) C, as a new matrix with the union of the patterns.
      static std::unique_ptr<Epetra_CrsMatrix>
      schur(const TrilinosWrappers::SparseMatrix &A, const TrilinosWrappers::SparseMatrix &B,
            const TrilinosWrappers::MPI::Vector &d, const TrilinosWrappers::SparseMatrix &C)
      {
        TrilinosWrappers::SparseMatrix BdC;
        B.mmult(BdC, C, d);
        Epetra_CrsMatrix *S = nullptr;
        AssertThrow(EpetraExt::MatrixMatrix::Add(A.trilinos_matrix(), false, 1.0,
                                                 BdC.trilinos_matrix(), false, -1.0, S) == 0,
                    ExcMessage("the Schur complement's sum failed"));
        S->FillComplete(A.trilinos_matrix().DomainMap(), A.trilinos_matrix().RangeMap());
        return std::unique_ptr<Epetra_CrsMatrix>(S);
      }

      // 1 / the diagonal of a block (1 where it vanishes: rows without that unknown).
      static TrilinosWrappers::MPI::Vector
      inverse_diagonal(const Epetra_CrsMatrix &A, const IndexSet &owned, MPI_Comm comm)
      {
        Epetra_Vector diagonal(A.RowMap());
        A.ExtractDiagonalCopy(diagonal);
        TrilinosWrappers::MPI::Vector d(owned, comm);
        for (int i = 0; i < diagonal.MyLength(); ++i)
          d.trilinos_vector()[0][i] = diagonal[i] != 0. ? 1. / diagonal[i] : 1.;
        return d;
      }

      void
      initialize(const TrilinosWrappers::SparseMatrix &J)
      {
        for (auto *inverse : {&amg_u, &amg_v, &amg_p})
          inverse->clear();
        extract(J);
        const auto D_u = inverse_diagonal(block[U][U].trilinos_matrix(), owned[U], comm);
        S_v            = schur(block[V][V], block[V][U], D_u, block[U][V]);
        const auto D_v = inverse_diagonal(*S_v, owned[V], comm);
        S_p            = schur(block[P][P], block[P][V], D_v, block[V][P]);
        // Velocity and displacement: vector-valued, convection and ALE terms make them
        // non-symmetric; the pressure's Schur complement is a (negative) diffusion of the
        // discontinuous pressure.
        TrilinosWrappers::PreconditionAMG::AdditionalData vector_data;
        vector_data.elliptic              = false;
        vector_data.n_cycles              = 1;
        vector_data.smoother_sweeps       = 2;
        vector_data.aggregation_threshold = 0.02;
        vector_data.constant_modes = constant_modes[U];
        amg_u.initialize(block[U][U].trilinos_matrix(), vector_data, direct_blocks);
        vector_data.constant_modes = constant_modes[V];
        amg_v.initialize(*S_v, vector_data, direct_blocks);
        TrilinosWrappers::PreconditionAMG::AdditionalData scalar_data = vector_data;
        scalar_data.constant_modes.clear();
        amg_p.initialize(*S_p, scalar_data, direct_blocks);
      }

      // dst = P^-1 src (the sweep of the file's comment), on the Jacobian's owned DoFs.
      void
      vmult(TrilinosWrappers::MPI::Vector &dst, const TrilinosWrappers::MPI::Vector &src) const
      {

        const IndexSet &owned_dofs = src.locally_owned_elements();
        for (const auto i : owned_dofs)
          r[block_of[i]][index_in_block[i]] = src[i];
        for (auto &v : r)
          v.compress(VectorOperation::insert);
        // u* from the displacement rows, then its effect taken from the others
        amg_u.vmult(y[U], r[U]);
        block[V][U].vmult(t[V], y[U]);
        r[V] -= t[V];
        block[P][U].vmult(t[P], y[U]);
        r[P] -= t[P];
        // the velocity-pressure saddle point, SIMPLE-wise
        amg_v.vmult(y[V], r[V]);
        block[P][V].vmult(t[P], y[V]);
        t[P].sadd(-1., 1., r[P]);
        amg_p.vmult(y[P], t[P]);
        block[V][P].vmult(t[V], y[P]);
        t[V].sadd(-1., 1., r[V]);
        amg_v.vmult(y[V], t[V]);
        // u again, now with the velocity
        block[U][V].vmult(t[U], y[V]);
        // r[U] was used for u* only: it is the displacement rows' right-hand side still
        t[U].sadd(-1., 1., r[U]);
        amg_u.vmult(y[U], t[U]);
        for (const auto i : owned_dofs)
          dst[i] = y[block_of[i]][index_in_block[i]];
        dst.compress(VectorOperation::insert);
      }
    };
  } // namespace internal
} // namespace aortic
