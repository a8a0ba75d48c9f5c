// The constitutive laws of the model, written once for plain numbers and for the automatic
// differentiation numbers of the Jacobian, and used by the assembly, the rupture's pressure
// initialisation and any post-processing of stresses.
//
// Kinematics: F = I + grad u (gradients with respect to the reference coordinates X),
// J = det F, E = (F^T F - I)/2 (Green-Lagrange).
// Fluid (Newtonian, incompressible, in ALE form): sigma_f = -p I + rho nu (grad_x v + grad_x v^T)
// with grad_x v = grad v F^-1, pulled back as J sigma_f F^-T.
// Solid (St. Venant-Kirchhoff): Sigma = 2 mu E + lambda tr(E) I (second Piola-Kirchhoff),
// P = F Sigma (first Piola-Kirchhoff), sigma = J^-1 F Sigma F^T (Cauchy); mu, lambda [Pa]
// from E_s and nu_s (parameters::Solid::mu, lambda).
#pragma once

#include <deal.II/base/tensor.h>

namespace aortic::constitutive
{
  /** F = I + grad u [1]. */
  template <int dim, typename Number>
  dealii::Tensor<2, dim, Number>
  deformation_gradient(const dealii::Tensor<2, dim, Number> &grad_u)
  {
    dealii::Tensor<2, dim, Number> F = grad_u;
    for (unsigned int d = 0; d < dim; ++d)
      F[d][d] += 1.;
    return F;
  }

  /**
   * Fluid Cauchy stress pulled back to the reference configuration (first Piola-Kirchhoff
   * form): J sigma_f F^-T [Pa], with @p with_pressure false the viscous part alone.
   */
  template <int dim, typename Number>
  dealii::Tensor<2, dim, Number>
  fluid_piola_stress(const Number &J, const dealii::Tensor<2, dim, Number> &F_inv,
                     const dealii::Tensor<2, dim, Number> &grad_v, const Number &p,
                     const double rho_nu, const bool with_pressure)
  {
    const dealii::Tensor<2, dim, Number> F_inv_T  = transpose(F_inv);
    const dealii::Tensor<2, dim, Number> grad_x_v = grad_v * F_inv; // spatial velocity gradient
    dealii::Tensor<2, dim, Number>       sigma    = rho_nu * (grad_x_v + transpose(grad_x_v));
    if (with_pressure)
      for (unsigned int d = 0; d < dim; ++d)
        sigma[d][d] -= p;
    return J * sigma * F_inv_T;
  }

  /** St. Venant-Kirchhoff second Piola-Kirchhoff stress Sigma = 2 mu E + lambda tr(E) I [Pa]. */
  template <int dim, typename Number>
  dealii::Tensor<2, dim, Number>
  svk_second_piola_stress(const dealii::Tensor<2, dim, Number> &F, const double mu,
                          const double lambda)
  {
    dealii::Tensor<2, dim, Number> E = 0.5 * (transpose(F) * F);
    for (unsigned int d = 0; d < dim; ++d)
      E[d][d] -= 0.5;
    const Number                   trace_E = trace(E);
    dealii::Tensor<2, dim, Number> S       = 2. * mu * E;
    for (unsigned int d = 0; d < dim; ++d)
      S[d][d] += lambda * trace_E;
    return S;
  }

  /** St. Venant-Kirchhoff first Piola-Kirchhoff stress F Sigma [Pa]. */
  template <int dim, typename Number>
  dealii::Tensor<2, dim, Number>
  svk_piola_stress(const dealii::Tensor<2, dim, Number> &F, const double mu, const double lambda)
  {
    return F * svk_second_piola_stress(F, mu, lambda);
  }

  /** St. Venant-Kirchhoff Cauchy stress J^-1 F Sigma F^T [Pa]. */
  template <int dim, typename Number>
  dealii::Tensor<2, dim, Number>
  svk_cauchy_stress(const dealii::Tensor<2, dim, Number> &F, const double mu, const double lambda)
  {
    return (1. / determinant(F)) * (svk_piola_stress(F, mu, lambda) * transpose(F));
  }
} // namespace aortic::constitutive
