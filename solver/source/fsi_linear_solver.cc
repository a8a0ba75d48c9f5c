// The linear solves of Newton's method: a direct factorization (MUMPS through Trilinos, or
// UMFPACK) of the Jacobian, reused while it is current.
#include "fsi_internal.h"

namespace aortic
{
  // ------------------------------------------------------------------ linear algebra

  template <int dim>
  void
  FSIProblem<dim>::factorize()
  {
    TimerOutput::Scope timer_scope(timer, "linear: factorization");
    if (prm.linear_solver.solver == "UMFPACK")
      umfpack.factorize(umfpack_matrix);
    else
      {
        const std::string name =
          prm.linear_solver.solver == "MUMPS" ? "Amesos_Mumps" : "Amesos_Klu";
        trilinos_direct = std::make_unique<TrilinosWrappers::SolverDirect>(
          direct_control, TrilinosWrappers::SolverDirect::AdditionalData(false, name));
        trilinos_direct->initialize(trilinos_matrix);
      }
    have_factorization = true;
  }

  template <int dim>
  void
  FSIProblem<dim>::solve_linear(const Vector<double> &rhs, Vector<double> &x)
  {
    TimerOutput::Scope timer_scope(timer, "linear: solve");
    const unsigned int n = rhs.size();
    x.reinit(n);
    const bool use_umfpack = prm.linear_solver.solver == "UMFPACK";
    const IndexSet all = complete_index_set(n);
    TrilinosWrappers::MPI::Vector b, y, Ay;
    if (!use_umfpack)
      {
        b.reinit(all, MPI_COMM_WORLD);
        y.reinit(all, MPI_COMM_WORLD);
        Ay.reinit(all, MPI_COMM_WORLD);
      }
    // x = A^-1 r with the factorization at hand.
    auto apply_inverse = [&](const Vector<double> &r, Vector<double> &out) {
      if (use_umfpack)
        umfpack.vmult(out, r);
      else
        {
          for (unsigned int i = 0; i < n; ++i)
            b[i] = r[i];
          b.compress(VectorOperation::insert);
          trilinos_direct->solve(y, b);
          for (unsigned int i = 0; i < n; ++i)
            out[i] = y[i];
        }
    };
    auto apply_matrix = [&](const Vector<double> &in, Vector<double> &out) {
      if (use_umfpack)
        umfpack_matrix.vmult(out, in);
      else
        {
          for (unsigned int i = 0; i < n; ++i)
            y[i] = in[i];
          y.compress(VectorOperation::insert);
          trilinos_matrix.vmult(Ay, y);
          for (unsigned int i = 0; i < n; ++i)
            out[i] = Ay[i];
        }
    };
    apply_inverse(rhs, x);
    // Iterative refinement: the monolithic matrix mixes scales from alpha_u ~ 1e-8 (mesh
    // motion) to E_s ~ 1e6 Pa (solid), where one direct solve alone can lose many digits.
    // With the matrix still current, a few back-substitutions recover them cheaply.
    if (jacobian_is_current)
      {
        Vector<double> r(n), correction(n);
        const double   b_norm = rhs.l2_norm();
        for (unsigned int k = 0; k < 4 && b_norm > 0; ++k)
          {
            apply_matrix(x, r);
            r.sadd(-1., 1., rhs);
            if (getenv("AORTIC_DEBUG"))
              std::cout << "      refinement " << k << ": |b - A x|/|b| = " << r.l2_norm() / b_norm
                        << std::endl;
            if (r.l2_norm() <= 1e-12 * b_norm)
              break;
            apply_inverse(r, correction);
            x += correction;
          }
      }
    zero_constraints.distribute(x);
  }

  template <int dim>
  void
  FSIProblem<dim>::jacobian_vmult(const Vector<double> &src, Vector<double> &dst) const
  {
    dst.reinit(src.size());
    if (prm.linear_solver.solver == "UMFPACK")
      umfpack_matrix.vmult(dst, src);
    else
      {
        const IndexSet                all = complete_index_set(src.size());
        TrilinosWrappers::MPI::Vector in(all, MPI_COMM_WORLD), out(all, MPI_COMM_WORLD);
        for (unsigned int i = 0; i < src.size(); ++i)
          in[i] = src[i];
        in.compress(VectorOperation::insert);
        trilinos_matrix.vmult(out, in);
        for (unsigned int i = 0; i < src.size(); ++i)
          dst[i] = out[i];
      }
  }

  template void FSIProblem<2>::factorize();
  template void FSIProblem<2>::solve_linear(const Vector<double> &, Vector<double> &);
  template void FSIProblem<2>::jacobian_vmult(const Vector<double> &, Vector<double> &) const;
  template void FSIProblem<3>::factorize();
  template void FSIProblem<3>::jacobian_vmult(const Vector<double> &, Vector<double> &) const;
  template void FSIProblem<3>::solve_linear(const Vector<double> &, Vector<double> &);
} // namespace aortic
