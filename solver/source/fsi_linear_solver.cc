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
    TrilinosWrappers::MPI::Vector b, y, Ay; // on this process alone, like the matrix
    if (!use_umfpack)
      {
        b.reinit(all, MPI_COMM_SELF);
        y.reinit(all, MPI_COMM_SELF);
        Ay.reinit(all, MPI_COMM_SELF);
      }
    // x = A^-1 r with the factorization at hand. The vectors are copied whole: on one
    // process the Trilinos vector's local values are the global ones, in order (element-wise
    // access would look every index up in its map).
    auto apply_inverse = [&](const Vector<double> &r, Vector<double> &out) {
      if (use_umfpack)
        umfpack.vmult(out, r);
      else
        {
          std::copy(r.begin(), r.end(), b.begin());
          trilinos_direct->solve(y, b);
          std::copy(y.begin(), y.end(), out.begin());
        }
    };
    auto residual_norm = [&](const Vector<double> &x_now, Vector<double> &r) {
      if (use_umfpack)
        umfpack_matrix.vmult(r, x_now);
      else
        {
          std::copy(x_now.begin(), x_now.end(), y.begin());
          trilinos_matrix.vmult(Ay, y);
          std::copy(Ay.begin(), Ay.end(), r.begin());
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
        const IndexSet                all = complete_index_set(src.size());
        TrilinosWrappers::MPI::Vector in(all, MPI_COMM_SELF), out(all, MPI_COMM_SELF);
        std::copy(src.begin(), src.end(), in.begin());
        trilinos_matrix.vmult(out, in);
        std::copy(out.begin(), out.end(), dst.begin());
      }
  }

  template void FSIProblem<2>::factorize();
  template void FSIProblem<2>::solve_linear(const Vector<double> &, Vector<double> &);
  template void FSIProblem<2>::jacobian_vmult(const Vector<double> &, Vector<double> &) const;
  template void FSIProblem<3>::factorize();
  template void FSIProblem<3>::jacobian_vmult(const Vector<double> &, Vector<double> &) const;
  template void FSIProblem<3>::solve_linear(const Vector<double> &, Vector<double> &);
} // namespace aortic
