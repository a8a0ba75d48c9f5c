// Kinematics shared by the FSI assembly, its functionals and the rupture functionals: the
// deformation gradient from a finite element state, and the points where det F is checked.
#ifndef aortic_kinematics_h
#define aortic_kinematics_h

#include <deal.II/base/quadrature_lib.h>
#include <deal.II/fe/fe_values.h>
#include <deal.II/lac/vector.h>

#include <vector>

namespace aortic
{
  /**
   * F = I + grad u [1] at quadrature point q of @p fev (cell or face values), from the
   * displacement components (dim .. 2 dim - 1) of the global @p state (a deal.II vector
   * holding the values of @p dofs).
   */
  template <int dim, typename VectorType>
  dealii::Tensor<2, dim>
  deformation_gradient_at(const dealii::FiniteElement<dim> &fe, const dealii::FEValuesBase<dim> &fev,
                          const unsigned int q, const VectorType &state,
                          const std::vector<dealii::types::global_dof_index> &dofs)
  {
    dealii::Tensor<2, dim> F;
    for (unsigned int d = 0; d < dim; ++d)
      F[d][d] = 1.;
    for (unsigned int i = 0; i < fe.n_dofs_per_cell(); ++i)
      {
        const unsigned int c = fe.system_to_component_index(i).first;
        if (c >= dim && c < 2 * dim)
          {
            const dealii::Tensor<1, dim> g = fev.shape_grad(i, q);
            for (unsigned int j = 0; j < dim; ++j)
              F[c - dim][j] += state[dofs[i]] * g[j];
          }
      }
    return F;
  }

  /**
   * The points of a cell where det F is checked and its minimum reported: the Gauss points of
   * the assembly and the Gauss-Lobatto points of the same order, which for Q_k are the
   * element's nodes (vertices, edge and face midpoints, centre). J is a polynomial, and a
   * cell that folds over shows J <= 0 at its vertices first, where the Gauss points do not
   * look (a converted cell reached J = -0.044 at a vertex with J = 0.026 at every Gauss
   * point). The weights are of no use and set to 1.
   */
  template <int dim>
  dealii::Quadrature<dim>
  det_F_sample_points(const unsigned int degree)
  {
    const dealii::QGauss<dim>        gauss(degree + 1);
    const dealii::QGaussLobatto<dim> lobatto(degree + 1);
    std::vector<dealii::Point<dim>>  points = gauss.get_points();
    points.insert(points.end(), lobatto.get_points().begin(), lobatto.get_points().end());
    return dealii::Quadrature<dim>(points, std::vector<double>(points.size(), 1.));
  }
} // namespace aortic

#endif
