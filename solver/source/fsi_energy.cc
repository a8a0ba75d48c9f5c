// The energy terms of a state (Output/Energy balance): what the balance of mechanical
// energy of the whole domain is made of,
//   d/dt (kinetic + elastic) = inlet power + outlet power - dissipation,
// each evaluated from the discrete fields by quadrature, so that the balance over a cycle
// closes up to the discretisation error. The fluid-solid interfaces do not appear: the
// traction's work on the fluid is minus its work on the solid. Walls with v = 0 give no
// power; the inlet and outlets, whose mesh is fixed, give (sigma n) . v - rho/2 |v|^2 v . n
// (the work of the traction and the kinetic energy carried in).
#include "fsi_internal.h"

#include <algorithm>
#include <array>

namespace aortic
{
  template <int dim>
  EnergyTerms
  FSIProblem<dim>::compute_energy(const StateVector &state) const
  {
    require_ghosts(state, "compute_energy");
    EnergyTerms          e;
    const QGauss<dim>     quad(fe.degree + 1);
    const QGauss<dim - 1> face_quad(fe.degree + 1);
    FEValues<dim>         fv(mapping, fe, quad, update_values | update_gradients | update_JxW_values);
    FEFaceValues<dim>     ff(mapping, fe, face_quad,
                             update_values | update_gradients | update_JxW_values |
                               update_normal_vectors);
    const unsigned int    n = fe.n_dofs_per_cell();
    const std::vector<unsigned int> component = dof_components(fe);
    std::vector<types::global_dof_index> dofs(n);
    std::vector<double>                  local(n);
    const double rho_f = prm.fluid.density, mu_f = rho_f * prm.fluid.kinematic_viscosity;
    const double rho_s = prm.solid.density;
    const double kappa = prm.solid.foundation_stiffness, eta = prm.solid.foundation_damping;
    PointState<dim, double> st;
    // each process its own cells, the sums then over the processes
    for (const auto &cell : dof_handler.active_cell_iterators())
      {
        if (!is_active(cell->material_id()) || !cell->is_locally_owned())
          continue;
        const bool fluid = is_fluid_cell(cell);
        fv.reinit(cell);
        cell->get_dof_indices(dofs);
        for (unsigned int i = 0; i < n; ++i)
          local[i] = state[dofs[i]];
        for (unsigned int q = 0; q < fv.n_quadrature_points; ++q)
          {
            evaluate_state(fv, q, component, local, st);
            const Tensor<2, dim> F  = deformation_gradient(st.grad_u);
            const double         J  = determinant(F);
            const double         dX = fv.JxW(q);
            if (fluid)
              {
                // on the current configuration: dx = J dX, grad_x v = grad_X v F^-1
                const Tensor<2, dim> grad_v = st.grad_v * invert(F);
                const Tensor<2, dim> eps    = 0.5 * (grad_v + transpose(grad_v));
                e.kinetic += 0.5 * rho_f * (st.v * st.v) * J * dX;
                e.dissipation += 2. * mu_f * scalar_product(eps, eps) * J * dX;
              }
            else
              {
                Tensor<2, dim> E = 0.5 * (transpose(F) * F);
                for (unsigned int d = 0; d < dim; ++d)
                  E[d][d] -= 0.5;
                e.kinetic += 0.5 * rho_s * (st.v * st.v) * dX;
                const double mu_s     = prm.solid.mu(cell->material_id());
                const double lambda_s = prm.solid.lambda(cell->material_id());
                e.elastic += (mu_s * scalar_product(E, E) + 0.5 * lambda_s * trace(E) * trace(E) +
                              0.5 * kappa * (st.u * st.u)) *
                             dX;
                e.dissipation += eta * (st.v * st.v) * dX;
              }
          }
        for (const unsigned int f : cell->face_indices())
          {
            if (!cell->face(f)->at_boundary())
              continue;
            const types::boundary_id b = cell->face(f)->boundary_id();
            const auto &velocity = prm.bc.velocity;
            const bool  inlet    = fluid && std::any_of(velocity.begin(), velocity.end(),
                                                    [b](const auto &v) { return v.boundary_id == b; });
            const bool  outlet   = fluid && std::find(prm.bc.do_nothing.begin(),
                                                   prm.bc.do_nothing.end(), b) !=
                                               prm.bc.do_nothing.end();
            const parameters::BoundaryConditions::RobinSupport *support = nullptr;
            if (!fluid)
              for (const auto &candidate : prm.bc.robin_support)
                if (candidate.boundary_id == b)
                  support = &candidate;
            if (!inlet && !outlet && !support)
              continue;
            ff.reinit(cell, f);
            for (unsigned int q = 0; q < ff.n_quadrature_points; ++q)
              {
                evaluate_state(ff, q, component, local, st);
                const double dA = ff.JxW(q);
                if (support)
                  {
                    e.elastic += 0.5 * support->stiffness * (st.u * st.u) * dA;
                    e.dissipation += support->damping * (st.v * st.v) * dA;
                    continue;
                  }
                // sigma = -p I + mu (grad v + grad v^T) on the current configuration, n da
                // = J F^-T N dA outward; the power into the domain is minus the outflow's
                const Tensor<2, dim> F      = deformation_gradient(st.grad_u);
                const Tensor<2, dim> F_inv  = invert(F);
                const Tensor<2, dim> grad_v = st.grad_v * F_inv;
                Tensor<2, dim>       sigma  = mu_f * (grad_v + transpose(grad_v));
                for (unsigned int d = 0; d < dim; ++d)
                  sigma[d][d] -= st.p;
                const Tensor<1, dim> n_da = determinant(F) * (transpose(F_inv) * ff.normal_vector(q));
                const double power =
                  ((sigma * n_da) * st.v - 0.5 * rho_f * (st.v * st.v) * (st.v * n_da)) * dA;
                (inlet ? e.inlet_power : e.outlet_power) += power;
              }
          }
      }
    std::array<double, 5> terms{{e.kinetic, e.elastic, e.dissipation, e.inlet_power, e.outlet_power}};
    Utilities::MPI::sum(ArrayView<const double>(terms), mpi_communicator, ArrayView<double>(terms));
    e.kinetic      = terms[0];
    e.elastic      = terms[1];
    e.dissipation  = terms[2];
    e.inlet_power  = terms[3];
    e.outlet_power = terms[4];
    return e;
  }

  template EnergyTerms FSIProblem<2>::compute_energy(const StateVector &) const;
  template EnergyTerms FSIProblem<3>::compute_energy(const StateVector &) const;
} // namespace aortic
