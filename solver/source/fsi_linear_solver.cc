// The linear solves of Newton's method: a direct factorization (MUMPS through Trilinos, or
// UMFPACK) of the Jacobian, reused while it is current. On N processes the matrix's rows and
// the solves' vectors are distributed (each process its own DoFs) and the result gathered.
#include "fsi_internal.h"

namespace aortic
{
  // ------------------------------------------------------------------ linear algebra

  template <int dim>
  void
  FSIProblem<dim>::factorize()
  {
    TimerOutput::Scope timer_scope(timer, "linear: factorization");
    if (prm.linear_solver.solver == "FGMRES")
      build_block_preconditioner(); // its "factorization": the blocks and their AMG
    else if (prm.linear_solver.solver == "UMFPACK")
      umfpack.factorize(umfpack_matrix);
    else
      {
        if (!direct_solver || !prm.linear_solver.reuse_analysis)
          {
            // The pattern's symbolic analysis, once (setup() drops it with the pattern).
            const std::string name =
              prm.linear_solver.solver == "MUMPS" ? "Amesos_Mumps" : "Amesos_Klu";
            direct_solver.reset(); // before the problem it refers to
            direct_problem = std::make_unique<Epetra_LinearProblem>();
            direct_problem->SetOperator(
              const_cast<Epetra_CrsMatrix *>(&trilinos_matrix.trilinos_matrix()));
            Amesos factory;
            direct_solver.reset(factory.Create(name.c_str(), *direct_problem));
            AssertThrow(direct_solver, ExcMessage("Amesos has no solver " + name));
            AssertThrow(direct_solver->SymbolicFactorization() == 0,
                        ExcMessage(name + ": the symbolic factorization failed"));
          }
        if (direct_solver->NumericFactorization() != 0)
          throw std::runtime_error(
            "the direct solver could not factorize the Jacobian (singular matrix?)");
      }
    have_factorization = true;
  }

  template <int dim>
  void
  FSIProblem<dim>::solve_linear(const Vector<double> &rhs, Vector<double> &x)
  {
    TimerOutput::Scope timer_scope(timer, "linear: solve");
    if (prm.linear_solver.solver == "FGMRES")
      return solve_iterative(rhs, x);
    const unsigned int n = rhs.size();
    x.reinit(n);
    const bool use_umfpack = prm.linear_solver.solver == "UMFPACK";
    // The Trilinos matrix's maps number the DoFs as deal.II does, each process owning a
    // contiguous range: the direct solver and the matrix work on views of that range of
    // deal.II's vectors, without copies, and the rest comes from the other processes.
    const int first = owned_offsets[this_rank];
    auto view = [&](const Vector<double> &v) {
      return Epetra_Vector(View, trilinos_matrix.trilinos_matrix().DomainMap(),
                           const_cast<double *>(v.begin()) + first);
    };
    // x = A^-1 r with the factorization at hand.
    auto apply_inverse = [&](const Vector<double> &r, Vector<double> &out) {
      // timed apart: one of these per Newton iteration is the floor of a step's cost
      TimerOutput::Scope back_substitution(timer, "linear: back-substitution");
      if (use_umfpack)
        umfpack.vmult(out, r);
      else
        {
          Epetra_Vector b = view(r), y = view(out);
          direct_problem->SetLHS(&y);
          direct_problem->SetRHS(&b);
          AssertThrow(direct_solver->Solve() == 0,
                      ExcMessage("the direct solver's back-substitution failed"));
          gather_owned(out);
        }
    };
    auto residual_norm = [&](const Vector<double> &x_now, Vector<double> &r) {
      if (use_umfpack)
        umfpack_matrix.vmult(r, x_now);
      else
        {
          const Epetra_Vector in = view(x_now);
          Epetra_Vector       out = view(r);
          trilinos_matrix.trilinos_matrix().Multiply(false, in, out);
          gather_owned(r);
        }
      r.sadd(-1., 1., rhs);
      return r.l2_norm();
    };
    apply_inverse(rhs, x);
    // Iterative refinement: the monolithic matrix mixes scales from alpha_u ~ 1e-8 (mesh
    // motion) to E_s ~ 1e6 Pa (solid), where one direct solve alone can lose many digits.
    // With the matrix still current, a few back-substitutions recover them cheaply; once a
    // correction no longer halves |b - A x| the solve has reached its round-off floor
    // (about 1e-12 |b| on the Turek-Hron meshes), and further ones would only cost.
    if (jacobian_is_current)
      {
        Vector<double> r(n), correction(n), x_trial(n), r_trial(n);
        const double   b_norm = rhs.l2_norm();
        double         r_norm = residual_norm(x, r);
        for (unsigned int k = 0; k < 4 && r_norm > 1e-12 * b_norm; ++k)
          {
            apply_inverse(r, correction);
            x_trial = x;
            x_trial += correction;
            const double trial_norm = residual_norm(x_trial, r_trial);
            if (getenv("AORTIC_DEBUG"))
              std::cout << "      refinement " << k << ": |b - A x|/|b| = " << r_norm / b_norm
                        << " -> " << trial_norm / b_norm << std::endl;
            if (trial_norm < r_norm)
              {
                x.swap(x_trial);
                r.swap(r_trial);
              }
            if (!(trial_norm < 0.5 * r_norm))
              break;
            r_norm = trial_norm;
          }
      }
    zero_constraints.distribute(x);
  }

  template <int dim>
  void
  FSIProblem<dim>::jacobian_vmult(const Vector<double> &src, Vector<double> &dst) const
  {
    Assert(&src != &dst, ExcMessage("jacobian_vmult: src and dst must differ"));
    dst.reinit(src.size());
    if (prm.linear_solver.solver == "UMFPACK")
      umfpack_matrix.vmult(dst, src);
    else
      {
        const Epetra_Map   &map   = trilinos_matrix.trilinos_matrix().DomainMap();
        const int           first = owned_offsets[this_rank];
        const Epetra_Vector in(View, map, const_cast<double *>(src.begin()) + first);
        Epetra_Vector       out(View, map, dst.begin() + first);
        trilinos_matrix.trilinos_matrix().Multiply(false, in, out);
        gather_owned(dst);
      }
  }

  template void FSIProblem<2>::factorize();
  template void FSIProblem<2>::solve_linear(const Vector<double> &, Vector<double> &);
  template void FSIProblem<2>::jacobian_vmult(const Vector<double> &, Vector<double> &) const;
  template void FSIProblem<3>::factorize();
  template void FSIProblem<3>::jacobian_vmult(const Vector<double> &, Vector<double> &) const;
  template void FSIProblem<3>::solve_linear(const Vector<double> &, Vector<double> &);
} // namespace aortic
