// The three-element Windkessel (RCR) outlets: the vascular bed beyond an outlet as the
// pressure p_out = P_c + R_p Q it applies, with C dP_c/dt = Q - (P_c - P_ref) / R_d and Q the
// volume flux out through the outlet. p_out depends on the unknowns of the whole outlet,
// so the residual gets it from the state before each assembly, and the Jacobian gets its
// derivative as one rank-one term per outlet, s l g^T, kept beside the cells' matrix as two
// vectors (OutletCoupling): Newton stays exact, the coupling implicit, with the time
// scheme's theta in the ODE as in the rest of the weak form, and storage and work O(n).
// Each process holds the vectors' entries it owns, knowing from each DoF's owner whether
// it is free.
#include "fsi_internal.h"

namespace aortic
{
  template <int dim>
  void
  FSIProblem<dim>::setup_outlets()
  {
    const auto &outlets = prm.bc.windkessel;
    outlet_dofs.assign(outlets.size(), {});
    outlet_dof_free.assign(outlets.size(), {});
    outlet_faces.assign(outlets.size(), {});
    outlet_pressure.assign(outlets.size(), 0.);
    outlet_pressure_slope.assign(outlets.size(), 0.);
    windkessel_levels.at_solution.resize(outlets.size());
    for (unsigned int k = 0; k < outlets.size(); ++k)
      windkessel_levels.at_solution[k] = outlets[k].initial_pressure;
    windkessel_levels.at_old = windkessel_levels.at_solution;
    std::vector<types::global_dof_index> dofs(fe.n_dofs_per_cell());
    for (unsigned int k = 0; k < outlets.size(); ++k)
      {
        // Every active cell on the outlet, solid ones too: a cell that converts later
        // brings its face into the flux without a new sparsity pattern. Each process its
        // own cells' faces; the DoFs of all processes' faces in outlet_dofs, the same list
        // on every process.
        std::set<types::global_dof_index> on_outlet;
        for (const auto &cell : dof_handler.active_cell_iterators())
          if (cell->is_locally_owned() && is_active(cell->material_id()))
            for (const unsigned int f : cell->face_indices())
              if (cell->face(f)->at_boundary() &&
                  cell->face(f)->boundary_id() == outlets[k].boundary_id)
                {
                  outlet_faces[k].emplace_back(cell, f);
                  cell->get_dof_indices(dofs);
                  for (unsigned int i = 0; i < dofs.size(); ++i)
                    if (fe.has_support_on_face(i, f))
                      on_outlet.insert(dofs[i]);
                }
        std::set<types::global_dof_index> all;
        for (const auto &dofs : Utilities::MPI::all_gather(
               mpi_communicator, std::vector<types::global_dof_index>(on_outlet.begin(), on_outlet.end())))
          all.insert(dofs.begin(), dofs.end());
        outlet_dofs[k].assign(all.begin(), all.end());
        // Whether each is free, from its owner, whose constraints hold all of its own DoFs
        // (the constraints are homogeneous and without masters: a DoF is fixed or free).
        std::vector<unsigned char> free(outlet_dofs[k].size(), 0);
        for (unsigned int i = 0; i < free.size(); ++i)
          if (locally_owned_dofs.is_element(outlet_dofs[k][i]) &&
              !zero_constraints.is_constrained(outlet_dofs[k][i]))
            free[i] = 1;
        if (n_ranks > 1)
          AssertThrowMPI(MPI_Allreduce(MPI_IN_PLACE, free.data(), free.size(), MPI_UNSIGNED_CHAR,
                                       MPI_MAX, mpi_communicator));
        outlet_dof_free[k] = std::move(free);
        if (prm.output.verbose && n_ranks > 1)
          {
            // which processes own the outlet's rows (the test of the coupling on several
            // processes needs an outlet that the first does not own)
            unsigned int owned = 0;
            for (const auto d : outlet_dofs[k])
              owned += locally_owned_dofs.is_element(d);
            const auto counts = Utilities::MPI::gather(mpi_communicator, owned);
            if (is_root())
              {
                std::cout << "Windkessel outlet " << boundary_name(outlets[k].boundary_id)
                          << ": " << outlet_dofs[k].size() << " DoFs, owned by the processes";
                for (const unsigned int c : counts)
                  std::cout << " " << c;
                std::cout << std::endl;
              }
          }
      }
  }

  template <int dim>
  double
  FSIProblem<dim>::outlet_flux(const unsigned int k, const StateVector &state,
                               std::vector<double> *gradient,
                               std::vector<double> *load) const
  {
    // Q = int v . n da over the outlet's fluid faces, n da = J F^-T N dA (Nanson) on the
    // configuration of the state; the load int psi_v . n_theta dA that p_out multiplies
    // has the geometry of the pressure terms, theta J F^-T N + (1 - theta) J_o F_o^-T N.
    require_ghosts(state, "outlet_flux");
    require_ghosts(old_solution, "outlet_flux");
    const QGauss<dim - 1>    face_quad(fe.degree + 1);
    FEFaceValues<dim>        fv(mapping, fe, face_quad,
                                update_values | update_gradients | update_JxW_values |
                                  update_normal_vectors);
    const unsigned int       n = fe.n_dofs_per_cell();
    const std::vector<unsigned int> component = dof_components(fe);
    std::vector<types::global_dof_index> dofs(n);
    const auto position = [&](const types::global_dof_index dof) {
      return std::lower_bound(outlet_dofs[k].begin(), outlet_dofs[k].end(), dof) -
             outlet_dofs[k].begin();
    };
    if (gradient)
      gradient->assign(outlet_dofs[k].size(), 0.);
    if (load)
      load->assign(outlet_dofs[k].size(), 0.);
    const bool   transient = !prm.time.steady;
    const double th        = prm.time.steady ? 1. : theta;
    double       flux      = 0.;
    // Each process its own faces, the sums then over the processes (collective).
    for (const auto &[cell, f] : outlet_faces[k])
      {
        if (!is_fluid_cell(cell))
          continue;
        fv.reinit(cell, f);
        cell->get_dof_indices(dofs);
        std::vector<ADNumber> local(n);
        std::vector<double>   old_local(n);
        for (unsigned int j = 0; j < n; ++j)
          {
            local[j] = gradient ? ADNumber(n, j, state[dofs[j]]) : ADNumber(state[dofs[j]]);
            old_local[j] = old_solution[dofs[j]];
          }
        ADNumber                   face_flux = 0.;
        PointState<dim, ADNumber>  st;
        PointState<dim, double>    so;
        for (unsigned int q = 0; q < fv.n_quadrature_points; ++q)
          {
            evaluate_state(fv, q, component, local, st);
            const Tensor<2, dim, ADNumber> F = deformation_gradient(st.grad_u);
            const Tensor<1, dim, ADNumber> n_da =
              determinant(F) * (transpose(invert(F)) * fv.normal_vector(q));
            face_flux += (st.v * n_da) * fv.JxW(q);
            if (load)
              {
                Tensor<1, dim> n_theta;
                for (unsigned int d = 0; d < dim; ++d)
                  n_theta[d] = th * n_da[d].val();
                if (transient && th < 1)
                  {
                    evaluate_state(fv, q, component, old_local, so);
                    const Tensor<2, dim> F_o = deformation_gradient(so.grad_u);
                    n_theta += (1. - th) * determinant(F_o) *
                               (transpose(invert(F_o)) * fv.normal_vector(q));
                  }
                for (unsigned int i = 0; i < n; ++i)
                  if (component[i] < dim && fe.has_support_on_face(i, f))
                    (*load)[position(dofs[i])] +=
                      n_theta[component[i]] * fv.shape_value(i, q) * fv.JxW(q);
              }
          }
        flux += face_flux.val();
        if (gradient)
          for (unsigned int j = 0; j < n; ++j)
            if (fe.has_support_on_face(j, f))
              (*gradient)[position(dofs[j])] += face_flux.dx(j);
      }
    if (n_ranks > 1)
      {
        flux = Utilities::MPI::sum(flux, mpi_communicator);
        for (std::vector<double> *v : {gradient, load})
          if (v)
            Utilities::MPI::sum(ArrayView<const double>(*v), mpi_communicator, ArrayView<double>(*v));
      }
    return flux;
  }

  template <int dim>
  double
  FSIProblem<dim>::distal_pressure(const unsigned int k, const double flux_new,
                                   const double flux_old) const
  {
    const auto &w = prm.bc.windkessel[k];
    if (prm.time.steady)
      return w.reference_pressure + w.distal_resistance * flux_new;
    // C (P - P_o) / dt = theta (Q - (P - P_ref)/R_d) + (1 - theta) (Q_o - (P_o - P_ref)/R_d)
    const double P_o = windkessel_levels.at_old[k];
    if (!(time > time_old))
      return P_o; // no step (the state a run starts from): P_c is the old level's
    const double a = w.compliance / (time - time_old);
    return (P_o * (a - (1. - theta) / w.distal_resistance) + theta * flux_new +
            (1. - theta) * flux_old + w.reference_pressure / w.distal_resistance) /
           (a + theta / w.distal_resistance);
  }

  namespace
  {
    // The start-up factor of the outlet pressures at t [s] (Windkessel ramp time T [s]).
    double
    ramp(const double t, const double T)
    {
      return t < T ? 0.5 * (1. - std::cos(M_PI * t / T)) : 1.;
    }
  } // namespace

  template <int dim>
  void
  FSIProblem<dim>::update_outlet_pressures(const StateVector &state)
  {
    const double r = prm.time.steady ? 1. : ramp(time, prm.bc.windkessel_ramp_time);
    for (unsigned int k = 0; k < prm.bc.windkessel.size(); ++k)
      {
        const auto  &w        = prm.bc.windkessel[k];
        const double flux_new = outlet_flux(k, state);
        const double flux_old = prm.time.steady ? 0. : outlet_flux(k, old_solution);
        outlet_pressure[k] =
          r * (distal_pressure(k, flux_new, flux_old) + w.proximal_resistance * flux_new);
        double dP_c = w.distal_resistance; // dP_c/dQ of the new level
        if (!prm.time.steady)
          dP_c = time > time_old ?
                   theta / (w.compliance / (time - time_old) + theta / w.distal_resistance) :
                   0.;
        outlet_pressure_slope[k] = r * (w.proximal_resistance + dP_c);
      }
  }

  template <int dim>
  void
  FSIProblem<dim>::advance_windkessel()
  {
    for (unsigned int k = 0; k < prm.bc.windkessel.size(); ++k)
      windkessel_levels.at_solution[k] =
        distal_pressure(k, outlet_flux(k, solution),
                        prm.time.steady ? 0. : outlet_flux(k, old_solution));
  }

  template <int dim>
  void
  FSIProblem<dim>::set_outlet_coupling(const StateVector &state)
  {
    const unsigned int n_outlets = prm.bc.windkessel.size();
    OutletCoupling    &oc        = outlet_coupling;
    oc.slope.assign(outlet_pressure_slope.begin(), outlet_pressure_slope.end());
    oc.load.resize(n_outlets);
    oc.flux_gradient.resize(n_outlets);
    oc.inverse_load.clear(); // of the last factorization's Jacobian
    for (unsigned int k = 0; k < n_outlets; ++k)
      {
        std::vector<double> gradient, load;
        outlet_flux(k, state, &gradient, &load); // on every process (collective)
        // The free rows and columns only, which is what the homogeneous constraints leave
        // of the term (a fixed row keeps the identity the cells' assembly gave it); each
        // process the entries it owns.
        oc.load[k].reinit(partitioner);
        oc.flux_gradient[k].reinit(partitioner);
        const std::vector<types::global_dof_index> &dofs = outlet_dofs[k];
        for (unsigned int i = 0; i < dofs.size(); ++i)
          if (outlet_dof_free[k][i] && locally_owned_dofs.is_element(dofs[i]))
            {
              oc.load[k][dofs[i]]          = load[i];
              oc.flux_gradient[k][dofs[i]] = gradient[i];
            }
      }
  }

  template <int dim>
  void
  FSIProblem<dim>::add_outlet_coupling_product(const StateVector &src, StateVector &dst) const
  {
    const OutletCoupling &oc = outlet_coupling;
    for (unsigned int k = 0; k < oc.load.size(); ++k)
      dst.add(oc.slope[k] * (oc.flux_gradient[k] * src), oc.load[k]);
  }

  template <int dim>
  std::vector<typename FSIProblem<dim>::OutletState>
  FSIProblem<dim>::outlet_states() const
  {
    const double r = prm.time.steady ? 1. : ramp(time, prm.bc.windkessel_ramp_time);
    std::vector<OutletState> states(prm.bc.windkessel.size());
    for (unsigned int k = 0; k < states.size(); ++k)
      {
        states[k].flow_rate       = outlet_flux(k, solution);
        states[k].distal_pressure = windkessel_levels.at_solution[k];
        states[k].pressure =
          r * (states[k].distal_pressure + prm.bc.windkessel[k].proximal_resistance * states[k].flow_rate);
      }
    return states;
  }

  template void FSIProblem<2>::setup_outlets();
  template double FSIProblem<2>::outlet_flux(unsigned int, const StateVector &, std::vector<double> *, std::vector<double> *) const;
  template double FSIProblem<2>::distal_pressure(unsigned int, double, double) const;
  template void FSIProblem<2>::update_outlet_pressures(const StateVector &);
  template void FSIProblem<2>::advance_windkessel();
  template void FSIProblem<2>::set_outlet_coupling(const StateVector &);
  template void FSIProblem<2>::add_outlet_coupling_product(const StateVector &, StateVector &) const;
  template std::vector<FSIProblem<2>::OutletState> FSIProblem<2>::outlet_states() const;
  template void FSIProblem<3>::setup_outlets();
  template double FSIProblem<3>::outlet_flux(unsigned int, const StateVector &, std::vector<double> *, std::vector<double> *) const;
  template double FSIProblem<3>::distal_pressure(unsigned int, double, double) const;
  template void FSIProblem<3>::update_outlet_pressures(const StateVector &);
  template void FSIProblem<3>::advance_windkessel();
  template void FSIProblem<3>::set_outlet_coupling(const StateVector &);
  template void FSIProblem<3>::add_outlet_coupling_product(const StateVector &, StateVector &) const;
  template std::vector<FSIProblem<3>::OutletState> FSIProblem<3>::outlet_states() const;
} // namespace aortic
