// Checkpoints: the state of a transient run at the end of a step (the problem's solution,
// old level, the Windkessel pressures, cell states, last step size, snapshot records and the
// error control's two earlier levels, and the loop's RunState), in a CheckpointFile: each
// process writes its own DoFs' values; read back on a restart (on any number of
// processes), or by another run as its Time/Initial state (on the same mesh, or
// interpolated onto a refinement of it).
#include "fsi_internal.h"

namespace aortic
{
  namespace fs = std::filesystem;

  template <int dim>
  void
  FSIProblem<dim>::write_checkpoint(const RunState &state, const StepTable &table)
  {
    jacobian_is_current = false; // on every process, as below
    // The small part, which the first process writes; the DoF vectors, which each process
    // writes its own part of (collective).
    std::ostringstream out(std::ios::binary);
    std::ostringstream cells(std::ios::binary);
    cell_states.save(cells); // collective: the cells' states gathered on the first process
    if (is_root())
      {
        put_checkpoint_header(out, {parameter_fingerprint, state.step, state.t,
                                    state.largest_step_residual, last_step_size});
        put_doubles(out, outlets.levels.at_solution);
        put_doubles(out, outlets.levels.at_old);
        out << cells.str();
        std::string flags;
        for (const bool w : state.written)
          flags += w ? '1' : '0';
        put_string(out, flags);
        const std::uint64_t n_records = pvd_records.size();
        out.write(reinterpret_cast<const char *>(&n_records), sizeof n_records);
        for (const auto &[t, file] : pvd_records)
          {
            out.write(reinterpret_cast<const char *>(&t), sizeof t);
            put_string(out, file);
          }
        put_string(out, table.rows());
        // the error control (Time/Adaptive): its history and next step size
        for (const double h :
             {error_control.previous_step, error_control.step_before, state.next_step})
          out.write(reinterpret_cast<const char *>(&h), sizeof h);
        out.write(reinterpret_cast<const char *>(&state.implicit_steps),
                  sizeof state.implicit_steps);
        // Cells converted at the end of the step: the next step starts without the
        // predictor (their pressure was just initialised).
        const std::uint8_t converted = converted_since_step ? 1 : 0;
        out.write(reinterpret_cast<const char *>(&converted), sizeof converted);
        // The table's columns, as this run labels them (their entries are in the
        // fingerprint; this is what a reader of the table sees).
        put_string(out, table_header());
      }
    checkpoint_file.write(fs::path(prm.output.directory) / "checkpoint.bin", out.str(),
                          {&solution, &old_solution, &error_control.previous_level,
                           &error_control.level_before});
    jacobian_is_current = false;
  }

  template <int dim>
  void
  FSIProblem<dim>::read_checkpoint(RunState &state, StepTable &table)
  {
    const CheckpointFile::Contents contents =
      CheckpointFile::read_contents(fs::path(prm.output.directory) / "checkpoint.bin");
    std::istringstream     in(contents.small_part, std::ios::binary);
    const CheckpointHeader header      = get_checkpoint_header(in);
    const std::string     &fingerprint = header.fingerprint;
    if (fingerprint != parameter_fingerprint)
      {
        // Name the first entry that differs, so the user sees why.
        std::istringstream a(fingerprint), b(parameter_fingerprint);
        std::string        la, lb;
        while (std::getline(a, la) && std::getline(b, lb) && la == lb)
          ;
        throw std::runtime_error("it was written with other parameters (checkpoint: '" +
                                 Utilities::trim(la) + "', now: '" + Utilities::trim(lb) +
                                 "')");
      }
    const std::uint64_t step = header.step;
    state.largest_step_residual = header.largest_step_residual;
    last_step_size           = header.last_step_size;
    get_doubles(in, outlets.levels.at_solution, "Windkessel outlets");
    get_doubles(in, outlets.levels.at_old, "Windkessel outlets");
    cell_states.load(in);
    const std::string flags = get_string(in);
    if (flags.size() != state.written.size())
      throw std::runtime_error("it has another list of output times");
    for (unsigned int k = 0; k < flags.size(); ++k)
      state.written[k] = flags[k] == '1';
    std::uint64_t n_records = 0;
    in.read(reinterpret_cast<char *>(&n_records), sizeof n_records);
    pvd_records.clear();
    for (std::uint64_t k = 0; k < n_records && in; ++k)
      {
        double t = 0;
        in.read(reinterpret_cast<char *>(&t), sizeof t);
        pvd_records.emplace_back(t, get_string(in));
      }
    const std::string rows = get_string(in);
    for (double *h : {&error_control.previous_step, &error_control.step_before, &state.next_step})
      in.read(reinterpret_cast<char *>(h), sizeof *h);
    in.read(reinterpret_cast<char *>(&state.implicit_steps), sizeof state.implicit_steps);
    std::uint8_t converted = 0;
    in.read(reinterpret_cast<char *>(&converted), sizeof converted);
    converted_since_step = converted != 0;
    const std::string header_then = get_string(in);
    if (!in)
      throw std::runtime_error("the checkpoint is truncated");
    // The fingerprint holds the entries that label the columns; this catches the rest.
    if (header_then != table_header())
      throw std::runtime_error("its table has other columns (checkpoint: " +
                               Utilities::trim(header_then) + "; now: " +
                               Utilities::trim(table_header()) + ")");
    checkpoint_file.read_vector(contents, 0, solution);
    checkpoint_file.read_vector(contents, 1, old_solution);
    checkpoint_file.read_vector(contents, 2, error_control.previous_level);
    checkpoint_file.read_vector(contents, 3, error_control.level_before);
    state.step = static_cast<unsigned int>(step);
    state.t    = header.time;
    table.restore(rows);
  }

  template <int dim>
  double
  FSIProblem<dim>::read_initial_state(const std::string &file, RunState &state)
  {
    const CheckpointFile::Contents contents = CheckpointFile::read_contents(file);
    std::istringstream             in(contents.small_part, std::ios::binary);
    const CheckpointHeader         header = get_checkpoint_header(in);
    auto              theirs = fingerprint_entries(header.fingerprint);
    auto              ours   = fingerprint_entries(parameter_fingerprint);
    // A run from another's state starts a table of its own: the entries that label the
    // columns are its own business.
    for (auto *entries : {&theirs, &ours})
      for (auto e = entries->begin(); e != entries->end();)
        e = (e->first.rfind("Output/", 0) == 0 || e->first.rfind("Linear solver/", 0) == 0) ?
              entries->erase(e) :
              std::next(e);
    const std::string step_entry = "Time/Time step", mesh_entry = "Mesh/Global refinements";
    if (theirs.count(step_entry) == 0 || theirs.count(mesh_entry) == 0)
      throw std::runtime_error("it does not say its " + step_entry + " and " + mesh_entry);
    const double       source_dt          = std::stod(theirs.at(step_entry));
    const unsigned int source_refinements = std::stoul(theirs.at(mesh_entry));
    for (const std::string &entry : {step_entry, mesh_entry, std::string("Time/Initial state")})
      {
        theirs.erase(entry);
        ours.erase(entry);
      }
    for (const auto &[entry, value] : ours)
      if (theirs.count(entry) == 0 || theirs.at(entry) != value)
        throw std::runtime_error(
          "it was written with other parameters (checkpoint: '" + entry + " = " +
          (theirs.count(entry) ? theirs.at(entry) : std::string("(none)")) + "', now: '" +
          entry + " = " + value + "')");
    for (const auto &[entry, value] : theirs)
      if (ours.count(entry) == 0)
        throw std::runtime_error("it was written with an entry this run does not have ('" +
                                 entry + " = " + value + "')");
    if (source_refinements > prm.mesh.global_refinements)
      throw std::runtime_error("it is on a finer mesh (" + mesh_entry + " = " +
                               std::to_string(source_refinements) + ")");

    last_step_size = header.last_step_size;
    if (source_refinements == prm.mesh.global_refinements)
      {
        checkpoint_file.read_vector(contents, 0, solution);
        checkpoint_file.read_vector(contents, 1, old_solution);
        get_doubles(in, outlets.levels.at_solution, "Windkessel outlets");
        get_doubles(in, outlets.levels.at_old, "Windkessel outlets");
        cell_states.load(in);
        // The residual's scale is that of the step (its rows carry 1/dt): with another
        // step, its largest value is found again, as from t = 0.
        state.largest_step_residual =
          std::abs(source_dt - prm.time.time_step) <= 1e-12 * source_dt ?
            header.largest_step_residual :
            0.;
      }
    else
      {
        if (cell_states.has_failure_zones())
          throw std::runtime_error("with failure zones a run starts only from a checkpoint on "
                                   "its own mesh, and this one has " + mesh_entry + " = " +
                                   std::to_string(source_refinements));
        // The source's mesh and DoFs, rebuilt from the same file on each process (it is the
        // coarser one); each of its cells is the parent of cells of this mesh, so that
        // prolongation represents the same functions, exactly but next to curved boundaries
        // (there the children follow the manifold).
        Triangulation<dim> hierarchy;
        aortic::read_mesh<dim>(prm.mesh.file, hierarchy);
        if (source_refinements > 0)
          hierarchy.refine_global(source_refinements);
        std::vector<std::vector<Vector<double>>> source_values(2); // per level, per source cell
        {
          DoFHandler<dim> source_dofs(hierarchy);
          source_dofs.distribute_dofs(fe);
          // the canonical order of the source: first appearance over its cells' local DoFs
          std::vector<types::global_dof_index> canonical(source_dofs.n_dofs(),
                                                         numbers::invalid_dof_index),
            dofs(fe.n_dofs_per_cell());
          types::global_dof_index next = 0;
          for (const auto &cell : source_dofs.active_cell_iterators())
            {
              cell->get_dof_indices(dofs);
              for (const auto d : dofs)
                if (canonical[d] == numbers::invalid_dof_index)
                  canonical[d] = next++;
            }
          if (contents.n_dofs != source_dofs.n_dofs())
            throw std::runtime_error("the checkpoint has " + std::to_string(contents.n_dofs) +
                                     " unknowns, its mesh and element have " +
                                     std::to_string(source_dofs.n_dofs()));
          for (unsigned int level = 0; level < 2; ++level)
            {
              auto                &values       = source_values[level];
              const Vector<double> in_canonical = CheckpointFile::read_whole_vector(contents, level);
              for (const auto &cell : source_dofs.active_cell_iterators())
                {
                  cell->get_dof_indices(dofs);
                  Vector<double> local(dofs.size());
                  for (unsigned int i = 0; i < dofs.size(); ++i)
                    local[i] = in_canonical[canonical[dofs[i]]];
                  values.push_back(local);
                }
            }
          if (is_root())
            std::cout << "Initial state: interpolated from " << source_dofs.n_dofs() << " to "
                      << dof_handler.n_dofs() << " DoFs" << std::endl;
        }
        get_doubles(in, outlets.levels.at_solution, "Windkessel outlets");
        get_doubles(in, outlets.levels.at_old, "Windkessel outlets");
        // Refined as this mesh was, its active cells are this mesh's, each by its canonical
        // cell index (the same on both: the same coarse mesh, globally refined); each cell
        // this process holds takes its source ancestor's values, prolongated down the
        // children between. (The source is a whole serial mesh on every process anyway, and
        // so is this table of its cells.)
        hierarchy.refine_global(prm.mesh.global_refinements - source_refinements);
        AssertThrow(hierarchy.n_active_cells() == triangulation.n_global_active_cells(),
                    ExcMessage("the refined source mesh is not this mesh"));
        std::vector<typename Triangulation<dim>::active_cell_iterator> fine_of(
          hierarchy.n_active_cells(), hierarchy.end_active(hierarchy.n_levels() - 1));
        for (const auto &fine : hierarchy.active_cell_iterators())
          {
            const std::uint64_t index = canonical_cell_index(*fine);
            AssertThrow(index < fine_of.size(),
                        ExcMessage("the refined source mesh is not globally refined"));
            fine_of[index] = fine;
          }
        StateVector *targets[2] = {&solution, &old_solution};
        for (StateVector *v : targets)
          v->reinit(partitioner);
        Vector<double> local(fe.n_dofs_per_cell()), child(fe.n_dofs_per_cell());
        // The cells held in canonical order, as the cells of a serial run: a DoF shared by
        // cells takes the last one's values whatever the distribution (round-off apart).
        std::vector<std::pair<std::uint64_t, typename DoFHandler<dim>::active_cell_iterator>> held;
        for (const auto &cell : dof_handler.active_cell_iterators())
          if (!cell->is_artificial())
            held.emplace_back(canonical_cell_index(*cell), cell);
        std::sort(held.begin(), held.end(),
                  [](const auto &a, const auto &b) { return a.first < b.first; });
        for (const auto &[index, cell] : held)
          {
            AssertThrow(index < fine_of.size() && fine_of[index]->level() == cell->level(),
                        ExcMessage("the refined source mesh is not this mesh"));
            std::vector<unsigned int> path; // child numbers, from the source cell down
            typename Triangulation<dim>::cell_iterator ancestor = fine_of[index];
            while (ancestor->level() > static_cast<int>(source_refinements))
              {
                const auto parent = ancestor->parent();
                path.push_back(parent->child_iterator_to_index(ancestor));
                ancestor = parent;
              }
            for (unsigned int level = 0; level < 2; ++level)
              {
                local = source_values[level][ancestor->index()];
                for (auto c = path.rbegin(); c != path.rend(); ++c)
                  {
                    fe.get_prolongation_matrix(*c).vmult(child, local);
                    local = child;
                  }
                cell->set_dof_values(local, *targets[level]);
              }
          }
        for (StateVector *v : targets)
          v->update_ghost_values(); // the owners' values, as rounded on their cells
        // The residual's scale is the mesh's: its largest value is found again, as from t = 0.
        state.largest_step_residual = 0.;
      }
    converted_since_step = false;
    if (!in)
      throw std::runtime_error("the checkpoint is truncated");
    return header.time;
  }

  double
  checkpoint_time(const std::string &file)
  {
    std::istringstream in(CheckpointFile::read_contents(file).small_part, std::ios::binary);
    return get_checkpoint_header(in).time;
  }


  template void FSIProblem<2>::write_checkpoint(const RunState &, const StepTable &);
  template void FSIProblem<2>::read_checkpoint(RunState &, StepTable &);
  template double FSIProblem<2>::read_initial_state(const std::string &, RunState &);
  template void FSIProblem<3>::write_checkpoint(const RunState &, const StepTable &);
  template void FSIProblem<3>::read_checkpoint(RunState &, StepTable &);
  template double FSIProblem<3>::read_initial_state(const std::string &, RunState &);
} // namespace aortic
