// What a run reports: the functionals of a state (det F extremes, pressure and velocity
// extremes, probe displacements, drag and lift in the weak-residual form), and snapshots for
// ParaView (VTU and PVD) on the deformed configuration.
#include "fsi_internal.h"

namespace aortic
{
  // ------------------------------------------------------------------ functionals

  template <int dim>
  Functionals<dim>
  FSIProblem<dim>::compute_functionals(const StateVector &state) const
  {
    require_ghosts(state, "compute_functionals");
    Functionals<dim> out;
    out.min_J_fluid = out.min_J_solid = std::numeric_limits<double>::max();
    out.p_min                         = std::numeric_limits<double>::max();
    out.p_max                         = -std::numeric_limits<double>::max();

    const QGauss<dim>     quad(fe.degree + 1);
    const QGauss<dim - 1> face_quad(fe.degree + 1);
    // The extremes need values and gradients alone; the force's cell residual (on the few
    // cells at the body) has SUPG's second derivatives too, if SUPG is on.
    ScratchData           s(mapping, fe, face_quad, false);
    ScratchData           s_force(mapping, fe, face_quad, prm.fluid.supg);
    const unsigned int    n = fe.n_dofs_per_cell();
    std::vector<types::global_dof_index> dofs(n);
    std::vector<double>                  local(n), R(n);

    // Test function of the force: psi = e_k on the velocity DoFs of the wetted body
    // (force boundaries and solid cells of the force materials), 0 elsewhere.
    std::vector<bool> on_body(dof_handler.n_dofs(), false);
    const std::set<types::boundary_id> force_b(prm.output.force_boundaries.begin(),
                                               prm.output.force_boundaries.end());
    const std::set<types::material_id> force_m(prm.output.force_materials.begin(),
                                               prm.output.force_materials.end());
    for (const auto &cell : dof_handler.active_cell_iterators())
      {
        if (cell->is_artificial()) // no DoFs; the owned cells' neighbours are all here
          continue;
        cell->get_dof_indices(dofs);
        if (force_m.count(cell->material_id()))
          for (unsigned int i = 0; i < n; ++i)
            on_body[dofs[i]] = true;
        for (const unsigned int f : cell->face_indices())
          if (cell->face(f)->at_boundary() && force_b.count(cell->face(f)->boundary_id()))
            for (unsigned int i = 0; i < n; ++i)
              if (fe.has_support_on_face(i, f))
                on_body[dofs[i]] = true;
      }

    auto self = const_cast<FSIProblem<dim> *>(this);
    PointState<dim, double> st;
    for (const auto &cell : dof_handler.active_cell_iterators())
      {
        // each process its own cells, reduced below
        if (!is_active(cell->material_id()) || !cell->is_locally_owned())
          continue;
        begin_cell(s, cell, dofs);
        for (unsigned int i = 0; i < n; ++i)
          local[i] = state[dofs[i]];
        for (unsigned int q = 0; q < quad.size(); ++q)
          {
            evaluate_state(s.values(), q, s.component, local, st);
            if (s.fluid)
              {
                out.p_min = std::min(out.p_min, st.p);
                out.p_max = std::max(out.p_max, st.p);
              }
            out.v_max = std::max(out.v_max, st.v.norm());
          }
        // min J where the assembly checks it, so the table shows what stops a run.
        cell_min_J(s, local);
        double &min_J = s.fluid ? out.min_J_fluid : out.min_J_solid;
        min_J         = std::min(min_J, s.min_J);
        // Force on the body = minus the fluid's momentum residual tested with psi (the
        // discrete residual vanishes for test functions inside the fluid, so this is the
        // boundary integral of the traction, but far more accurate on coarse meshes).
        if (s.fluid && (!force_b.empty() || !force_m.empty()))
          {
            bool touches = false;
            for (unsigned int i = 0; i < n; ++i)
              touches = touches || on_body[dofs[i]];
            if (touches)
              {
                begin_cell(s_force, cell, dofs);
                self->cell_residual(s_force, local, R, true);
                for (unsigned int i = 0; i < n; ++i)
                  if (s.component[i] < dim && on_body[dofs[i]])
                    out.force[s.component[i]] -= R[i];
              }
          }
      }
    if (n_ranks > 1)
      {
        out.min_J_fluid = Utilities::MPI::min(out.min_J_fluid, mpi_communicator);
        out.min_J_solid = Utilities::MPI::min(out.min_J_solid, mpi_communicator);
        out.p_min       = Utilities::MPI::min(out.p_min, mpi_communicator);
        out.p_max       = Utilities::MPI::max(out.p_max, mpi_communicator);
        out.v_max       = Utilities::MPI::max(out.v_max, mpi_communicator);
        out.force       = Utilities::MPI::sum(out.force, mpi_communicator);
      }
    if (out.min_J_solid == std::numeric_limits<double>::max())
      out.min_J_solid = std::numeric_limits<double>::quiet_NaN();
    if (out.min_J_fluid == std::numeric_limits<double>::max())
      {
        out.min_J_fluid = std::numeric_limits<double>::quiet_NaN();
        out.p_min = out.p_max = std::numeric_limits<double>::quiet_NaN();
      }

    // The state at each probe from the process that owns its cell, then on every process.
    for (const auto &probe : probe_cells)
      {
        std::array<double, dim + 1> value{}; // u [m], p [Pa]; 0 but on the owner
        if (probe.owned)
          {
            const typename DoFHandler<dim>::active_cell_iterator cell(
              &triangulation, probe.cell->level(), probe.cell->index(), &dof_handler);
            FEValues<dim> at_point(mapping, fe, Quadrature<dim>(probe.unit), update_values);
            at_point.reinit(cell);
            std::vector<Vector<double>> values(1, Vector<double>(2 * dim + 1));
            at_point.get_function_values(state, values);
            for (unsigned int c = 0; c <= dim; ++c)
              value[c] = values[0][dim + c];
          }
        Utilities::MPI::sum(ArrayView<const double>(value), mpi_communicator, ArrayView<double>(value));
        Tensor<1, dim> u;
        for (unsigned int d = 0; d < dim; ++d)
          u[d] = value[d];
        out.probe_displacement.push_back(u);
        out.probe_pressure.push_back(value[dim]);
      }
    return out;
  }

  // ------------------------------------------------------------------ output

  namespace
  {
    // J = det(I + grad u) from the displacement components.
    template <int dim>
    class JacobianPostprocessor : public DataPostprocessorScalar<dim>
    {
    public:
      JacobianPostprocessor()
        : DataPostprocessorScalar<dim>("J", update_gradients)
      {}
      void
      evaluate_vector_field(const DataPostprocessorInputs::Vector<dim> &in,
                            std::vector<Vector<double>> &computed) const override
      {
        for (unsigned int q = 0; q < in.solution_gradients.size(); ++q)
          {
            Tensor<2, dim> F;
            for (unsigned int i = 0; i < dim; ++i)
              for (unsigned int j = 0; j < dim; ++j)
                F[i][j] = (i == j) + in.solution_gradients[q][dim + i][j];
            computed[q](0) = determinant(F);
          }
      }
    };

    // A file written under a temporary name and renamed, so that an interrupted run leaves
    // no half file under the real one; @p write fills the stream.
    template <typename Writer>
    void
    write_atomically(const std::filesystem::path &path, const Writer &write)
    {
      {
        std::ofstream out(path.string() + ".tmp");
        write(out);
        if (!out)
          throw std::runtime_error("cannot write " + path.string());
      }
      std::filesystem::rename(path.string() + ".tmp", path);
    }
  } // namespace

  template <int dim>
  void
  FSIProblem<dim>::write_timing() const
  {
    // The peak resident memory of every process (collective: before the first one alone
    // goes on), beside the times: what a larger case will need per DoF.
    Utilities::System::MemoryStats memory;
    Utilities::System::get_memory_stats(memory);
    const double peak    = memory.VmHWM / 1024.; // MB
    const double largest = Utilities::MPI::max(peak, mpi_communicator);
    const double all     = Utilities::MPI::sum(peak, mpi_communicator);
    if (!is_root())
      return; // the first process's times stand for all
    std::cout << "Peak memory: " << std::setprecision(4) << largest << " MB on the largest of "
              << n_ranks << " process(es), " << all << " MB in all (" << 1e6 * all / dof_handler.n_dofs()
              << " bytes per DoF)" << std::endl;
    const std::filesystem::path directory(prm.output.directory);
    write_atomically(directory / "resources.txt", [&](std::ostream &out) {
      out << "processes[1] cells[1] dofs[1] peak_memory_largest[MB] peak_memory_all[MB] "
             "linear_iterations[1]\n"
          << n_ranks << " " << triangulation.n_global_active_cells() << " " << dof_handler.n_dofs()
          << " " << std::setprecision(6) << largest << " " << all << " " << linear_iterations
          << "\n";
    });
    const auto calls = timer.get_summary_data(TimerOutput::n_calls);
    const auto wall  = timer.get_summary_data(TimerOutput::total_wall_time);
    write_atomically(directory / "timing.txt", [&](std::ostream &out) {
      out << "part calls[1] wall_time[s]\n";
      for (const auto &[section, seconds] : wall)
        {
          // one word per part: "assembly: residual" -> "assembly:residual"
          std::string name;
          for (const char c : section)
            if (c != ' ')
              name += c;
          out << name << " " << static_cast<unsigned long>(calls.at(section)) << " "
              << std::setprecision(6) << seconds << "\n";
        }
    });
  }

  template <int dim>
  void
  FSIProblem<dim>::write_snapshot(const StateVector &state, const double t,
                                  const std::string &name)
  {
    TimerOutput::Scope timer_scope(timer, "output");
    require_ghosts(state, "write_snapshot");
    const bool finite = std::all_of(state.begin(), state.begin() + state.locally_owned_size(),
                                    [](const double x) { return std::isfinite(x); });
    if (Utilities::MPI::min(finite ? 1 : 0, mpi_communicator) == 0)
      throw NonFiniteState("refusing to write snapshot '" + name +
                          "': the state holds non-finite values");
    namespace fs = std::filesystem;
    fs::create_directories(prm.output.directory);

    std::vector<std::string> names;
    std::vector<DataComponentInterpretation::DataComponentInterpretation> interp;
    for (unsigned int d = 0; d < dim; ++d)
      {
        names.push_back("velocity");
        interp.push_back(DataComponentInterpretation::component_is_part_of_vector);
      }
    for (unsigned int d = 0; d < dim; ++d)
      {
        names.push_back("displacement");
        interp.push_back(DataComponentInterpretation::component_is_part_of_vector);
      }
    names.push_back("pressure");
    interp.push_back(DataComponentInterpretation::component_is_scalar);

    Vector<float> state_of_cell(triangulation.n_active_cells()), material(triangulation.n_active_cells());
    Vector<float> conversion_time(triangulation.n_active_cells()); // rupture branch
    for (const auto &cell : triangulation.active_cell_iterators())
      {
        // 0 fluid, 1 solid, 2 converted (from the per-cell state), -1 inactive.
        const unsigned int i = cell->active_cell_index();
        state_of_cell[i]     = !is_active(cell->material_id()) ?
                                 -1.f :
                                 static_cast<float>(cell_states.state(i));
        conversion_time[i]   = cell_states.conversion_time(i); // s, -1 never
        material[i]          = cell->material_id();
      }

    JacobianPostprocessor<dim> jac;
    DataOut<dim>               data_out;
    data_out.attach_dof_handler(dof_handler);
    data_out.add_data_vector(state, names, DataOut<dim>::type_dof_data, interp);
    data_out.add_data_vector(state, jac);
    data_out.add_data_vector(state_of_cell, "cell_state");
    data_out.add_data_vector(material, "material_id");
    if (cell_states.has_failure_zones()) // rupture branch
      data_out.add_data_vector(conversion_time, "conversion_time");
    // The failure criteria's measure [Pa or J/m^3, the criterion's] and index [1], 0 where
    // no criterion applies or the cell is not solid.
    Vector<float> failure_measure(triangulation.n_active_cells()),
      failure_index(triangulation.n_active_cells()), damage(triangulation.n_active_cells());
    if (!failure_criteria.empty())
      {
        const auto field = failure_field(state);
        std::copy(field.measure.begin(), field.measure.end(), failure_measure.begin());
        std::copy(field.index.begin(), field.index.end(), failure_index.begin());
        for (unsigned int i = 0; i < damage.size(); ++i)
          damage[i] = cell_states.damage(i); // [1]
        data_out.add_data_vector(failure_measure, "failure_measure");
        data_out.add_data_vector(failure_index, "failure_index");
        if (prm.rupture.damage_time > 0.)
          data_out.add_data_vector(damage, "damage");
      }
    DataOutBase::VtkFlags flags;
    flags.time = t;
    data_out.set_flags(flags);
    data_out.build_patches(mapping, fe.degree, DataOut<dim>::curved_inner_cells);

    // Each file written atomically. On N processes each writes its own cells as
    // name.K.vtu, and the first the name.pvtu that joins them once all are written.
    const fs::path    directory(prm.output.directory);
    const std::string file = name + (n_ranks == 1 ? ".vtu" : ".pvtu");
    if (n_ranks == 1)
      write_atomically(directory / file, [&](std::ostream &out) { data_out.write_vtu(out); });
    else
      {
        auto piece = [&](const unsigned int rank) {
          return name + "." + Utilities::int_to_string(rank, Utilities::needed_digits(n_ranks)) +
                 ".vtu";
        };
        write_atomically(directory / piece(this_rank),
                         [&](std::ostream &out) { data_out.write_vtu(out); });
        MPI_Barrier(mpi_communicator);
        std::vector<std::string> pieces;
        for (unsigned int rank = 0; rank < n_ranks; ++rank)
          pieces.push_back(piece(rank));
        if (is_root())
          write_atomically(directory / file,
                           [&](std::ostream &out) { data_out.write_pvtu_record(out, pieces); });
      }
    pvd_records.emplace_back(t, file);
    if (!is_root())
      return;
    write_atomically(directory / "solution.pvd",
                     [&](std::ostream &out) { DataOutBase::write_pvd_record(out, pvd_records); });
  }


  // ------------------------------------------------------------------ the per-step table

  template <int dim>
  std::string
  FSIProblem<dim>::table_header() const
  {
    const std::string  force_unit = dim == 2 ? "N/m" : "N";
    std::ostringstream header;
    header << "time[s] newton_iterations[1] jacobian_builds[1] residual_l2[-] min_J_fluid[1] "
             "min_J_solid[1] p_min[Pa] p_max[Pa] v_max[m/s]";
    for (unsigned int k = 0; k < prm.output.probe_points.size(); ++k)
      for (unsigned int d = 0; d < dim; ++d)
        header << " probe" << k << "_u" << "xyz"[d] << "[m]";
    // the pressure there (0 in a solid, where it is pinned), as the lumens' pressures
    for (unsigned int k = 0; k < prm.output.probe_points.size(); ++k)
      header << " probe" << k << "_pressure[Pa]";
    if (!prm.output.force_boundaries.empty() || !prm.output.force_materials.empty())
      header << " drag[" << force_unit << "] lift[" << force_unit << "]";
    // time-step cuts always, the error control's with adaptive steps only, rupture
    // quantities with failure zones only
    const std::string size_unit = dim == 2 ? "m^2" : "m^3";
    header << " time_step_cuts[1]";
    if (prm.linear_solver.solver == "FGMRES") // Krylov iterations of the step's Newton solves
      header << " linear_iterations[1]";
    if (prm.time.adaptive)
      header << " time_step[s] error_estimate[1] rejected_steps[1]";
    if (cell_states.has_failure_zones())
      header << " converted_cells[1] false_lumen_area_ref[" << size_unit
            << "] false_lumen_area_cur[" << size_unit
            << "] min_J_converted[1] front_position[m] converted_length[m]";
    // at the front (intact cells beside fluid, where the tear may grow): 1 is failure
    if (!failure_criteria.empty())
      header << " front_failure_index[1]";
    if (!failure_criteria.empty() && prm.rupture.damage_time > 0.)
      header << " front_damage[1]";
    // Windkessel outlets: flux, the pressure applied and the distal pressure
    const std::string flux_unit = dim == 2 ? "m^2/s" : "m^3/s";
    for (const auto &w : prm.bc.windkessel)
      {
        const std::string name = boundary_name(w.boundary_id);
        header << " outlet_flow_" << name << "[" << flux_unit << "] outlet_pressure_" << name
               << "[Pa] distal_pressure_" << name << "[Pa]";
      }
    if (prm.output.energy_balance)
      {
        const std::string energy = dim == 2 ? "J/m" : "J", power = dim == 2 ? "W/m" : "W";
        header << " kinetic_energy[" << energy << "] elastic_energy[" << energy
               << "] dissipation_rate[" << power << "] inlet_power[" << power
               << "] outlet_power[" << power << "]";
      }
    header << " wall_time[s]\n";
    return header.str();
  }

  template <int dim>
  std::string
  FSIProblem<dim>::table_row(const double t, const NewtonInfo &info, const Functionals<dim> &f,
                             const double step_wall, const StepRecord &record) const
  {
    std::ostringstream row;
    row << std::setprecision(10) << t << " " << info.iterations << " " << info.jacobian_builds
        << " " << info.final_residual << " " << f.min_J_fluid << " " << f.min_J_solid << " "
        << f.p_min << " " << f.p_max << " " << f.v_max;
    for (const auto &u : f.probe_displacement)
      for (unsigned int d = 0; d < dim; ++d)
        row << " " << u[d];
    for (const double p : f.probe_pressure)
      row << " " << p;
    if (!prm.output.force_boundaries.empty() || !prm.output.force_materials.empty())
      row << " " << f.force[0] << " " << f.force[1];
    row << " " << record.cuts;
    if (prm.linear_solver.solver == "FGMRES")
      row << " " << info.linear_iterations;
    if (prm.time.adaptive)
      row << " " << record.size << " " << record.error << " " << record.rejected;
    if (cell_states.has_failure_zones())
      {
        const RuptureFunctionals r =
          compute_rupture_functionals(mapping, dof_handler, cell_states, solution,
                                      prm.rupture.vessel_axis);
        row << " " << r.converted_cells << " " << r.area_reference << " " << r.area_current
            << " " << r.min_J_converted << " " << r.front_position << " " << r.converted_length;
      }
    if (!failure_criteria.empty())
      {
        const auto [index, damage] =
          failure_criteria.front_state(triangulation, cell_states, failure_field(solution));
        row << " " << index;
        if (prm.rupture.damage_time > 0.)
          row << " " << damage;
      }
    for (const auto &o : outlet_states())
      row << " " << o.flow_rate << " " << o.pressure << " " << o.distal_pressure;
    if (prm.output.energy_balance)
      {
        const EnergyTerms e = compute_energy(solution);
        row << " " << e.kinetic << " " << e.elastic << " " << e.dissipation << " "
            << e.inlet_power << " " << e.outlet_power;
      }
    row << " " << step_wall << "\n";
    return row.str();
  }


  template Functionals<2> FSIProblem<2>::compute_functionals(const StateVector &) const;
  template void FSIProblem<2>::write_snapshot(const StateVector &, double, const std::string &);
  template Functionals<3> FSIProblem<3>::compute_functionals(const StateVector &) const;
  template void FSIProblem<3>::write_snapshot(const StateVector &, double, const std::string &);
  template void FSIProblem<2>::write_timing() const;
  template void FSIProblem<3>::write_timing() const;
  template std::string FSIProblem<2>::table_header() const;
  template std::string FSIProblem<3>::table_header() const;
  template std::string FSIProblem<2>::table_row(double, const NewtonInfo &, const Functionals<2> &, double, const StepRecord &) const;
  template std::string FSIProblem<3>::table_row(double, const NewtonInfo &, const Functionals<3> &, double, const StepRecord &) const;
} // namespace aortic
