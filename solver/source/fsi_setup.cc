// Setting up the FSI problem: the finite element, the mesh and its manifolds checked against
// the parameters, the DoFs, the constraints, the Dirichlet data and the time levels.
#include "fsi_block_preconditioner.h"
#include "fsi_internal.h"

#include <dlfcn.h>

namespace aortic
{
  namespace
  {
    // OpenBLAS's thread count, where the BLAS in use is OpenBLAS (looked up at run time, so
    // that another BLAS links and runs as well).
    void
    limit_blas_threads(const unsigned int threads)
    {
      if (threads == 0)
        return;
      using SetThreads = void (*)(int);
      if (auto set = reinterpret_cast<SetThreads>(dlsym(RTLD_DEFAULT, "openblas_set_num_threads")))
        set(static_cast<int>(threads));
    }
  } // namespace

  // ------------------------------------------------------------------ construction

  template <int dim>
  FSIProblem<dim>::FSIProblem(const parameters::All &prm_in, ExtraSources<dim> sources_in)
    : prm(prm_in)
    , sources(std::move(sources_in))
    , mpi_communicator(MPI_COMM_WORLD)
    , n_ranks(Utilities::MPI::n_mpi_processes(mpi_communicator))
    , this_rank(Utilities::MPI::this_mpi_process(mpi_communicator))
    , triangulation(mpi_communicator)
    , fe(FE_Q<dim>(prm_in.fe.degree), dim, FE_Q<dim>(prm_in.fe.degree), dim,
         FE_DGP<dim>(prm_in.fe.degree - 1), 1)
    , mapping(prm_in.fe.mapping_degree)
    , dof_handler(triangulation)
    , timer(std::cout, TimerOutput::never, TimerOutput::wall_times)
    , outlets(prm, mapping, fe, mpi_communicator,
              [this](const typename DoFHandler<dim>::active_cell_iterator &cell) {
                return is_fluid_cell(cell);
              })
  {
    fluid_materials.insert(prm.fluid.material_ids.begin(), prm.fluid.material_ids.end());
    solid_materials.insert(prm.solid.material_ids.begin(), prm.solid.material_ids.end());
    inactive_materials.insert(prm.inactive.material_ids.begin(), prm.inactive.material_ids.end());
    MultithreadInfo::set_thread_limit(prm.output.threads);
    limit_blas_threads(prm.linear_solver.blas_threads);
    cell_states.set_zones(prm.rupture, prm.bc.constants); // rupture branch
    failure_criteria.set(prm.rupture);
    for (unsigned int level = 0; level < 2; ++level)
      {
        body_force[0][level] = make_parser<dim>(prm.fluid.body_force, dim, 0, prm.bc.constants);
        body_force[1][level] = make_parser<dim>(prm.solid.body_force, dim, 0, prm.bc.constants);
      }
    body_force_constant[0] = !varies(prm.fluid.body_force);
    body_force_constant[1] = !varies(prm.solid.body_force);
    set_time(time, time_old, theta);
  }

  template <int dim>
  FSIProblem<dim>::~FSIProblem()
  {
    dof_handler.clear();
  }

  template <int dim>
  void
  FSIProblem<dim>::set_state(const StateVector &new_solution, const StateVector &new_old)
  {
    AssertDimension(new_solution.size(), dof_handler.n_dofs());
    AssertDimension(new_old.size(), dof_handler.n_dofs());
    solution            = new_solution;
    old_solution        = new_old;
    solution.update_ghost_values();
    old_solution.update_ghost_values();
    jacobian_is_current = false;
    last_step_size      = 0.;
  }

  template <int dim>
  void
  FSIProblem<dim>::read_mesh()
  {
    TimerOutput::Scope t(timer, "mesh read");
    aortic::read_mesh<dim>(prm.mesh.file, reference_mesh);
  }

  template <int dim>
  void
  FSIProblem<dim>::setup()
  {
    TimerOutput::Scope t(timer, "setup");
    if (n_ranks > 1 && prm.linear_solver.solver != "MUMPS" && prm.linear_solver.solver != "FGMRES")
      throw ParameterError("Linear solver/Solver",
                           prm.linear_solver.solver + " factorises on one process; with " +
                             std::to_string(n_ranks) + " MPI processes use MUMPS (or FGMRES)");
    // --- the parameters must describe this mesh ---
    const Triangulation<dim> &mesh = get_triangulation(); // the reference mesh, once
    const MeshCensus census = take_census(mesh);
    for (const auto &[m, n] : census.cells_per_material)
      if (!is_fluid(m) && solid_materials.count(m) == 0 && is_active(m))
        throw ParameterError("Fluid/Material ids, Solid/Material ids",
                             "the mesh has " + std::to_string(n) + " cells of material " +
                               material_name(m) + " (id " + std::to_string(m) +
                               ") that neither list classifies");
    auto require_material = [&](const types::material_id m, const std::string &entry) {
      if (census.cells_per_material.count(m) == 0)
        throw ParameterError(entry, "material " + material_name(m) + " (id " +
                                      std::to_string(m) + ") does not occur in the mesh");
    };
    auto require_boundary = [&](const types::boundary_id b, const std::string &entry) {
      if (census.faces_per_boundary.count(b) == 0)
        throw ParameterError(entry, "boundary " + boundary_name(b) + " (id " + std::to_string(b) +
                                      ") does not occur in the mesh");
    };
    for (const auto m : prm.output.force_materials)
      require_material(m, "Output/Force materials");
    for (const auto &be : prm.bc.velocity)
      require_boundary(be.boundary_id, "Boundary conditions/Velocity");
    for (const auto &be : prm.bc.displacement)
      require_boundary(be.boundary_id, "Boundary conditions/Displacement");
    for (const auto b : prm.bc.do_nothing)
      require_boundary(b, "Boundary conditions/Do-nothing outflow");
    for (const auto &support : prm.bc.robin_support)
      {
        require_boundary(support.boundary_id, "Boundary conditions/Robin support");
        bool bounds_a_solid = false;
        for (const auto &cell : mesh.active_cell_iterators())
          if (solid_materials.count(cell->material_id()))
            for (const auto &face : cell->face_iterators())
              bounds_a_solid |= face->at_boundary() && face->boundary_id() == support.boundary_id;
        if (!bounds_a_solid)
          throw ParameterError("Boundary conditions/Robin support",
                               "boundary " + boundary_name(support.boundary_id) +
                                 " bounds no solid cell: the support acts on solid boundaries");
      }
    for (const auto b : prm.output.force_boundaries)
      require_boundary(b, "Output/Force boundaries");
    for (const auto b : prm.mesh.spherical_manifold_boundaries)
      require_boundary(b, "Mesh/Spherical manifold boundaries");
    cell_states.check_against_mesh(census); // rupture branch
    failure_criteria.check_against_mesh(census);

    // --- the mesh as read the coarse mesh of the forest, which p4est refines: each process
    // then holds its own cells, their ghost layer and the coarse cells elsewhere ---
    if (!distributed())
      {
        flatten_mesh(reference_mesh, triangulation);
        attach_manifolds(triangulation); // refinement and the mapping follow them
        if (prm.mesh.global_refinements > 0)
          triangulation.refine_global(prm.mesh.global_refinements);
        reference_mesh.clear();
      }

    // Every probe point must lie in the mesh (the reference configuration), or each step's
    // point evaluation would fail after all the work before it.
    locate_probes();

    // rupture branch: the per-cell state starts from the material ids
    cell_states.initialize(triangulation, [this](const types::material_id m) { return is_fluid(m); });
    failure_criteria.initialize(triangulation);
    smallest_cell_measure = std::numeric_limits<double>::max();
    for (const auto &cell : triangulation.active_cell_iterators())
      if (cell->is_locally_owned())
        smallest_cell_measure = std::min(smallest_cell_measure, cell->measure());
    smallest_cell_measure = Utilities::MPI::min(smallest_cell_measure, mpi_communicator);
    dof_handler.distribute_dofs(fe);
    old_levels.assign(triangulation.n_active_cells(), {}); // none computed on this mesh yet
    {
      // The shape functions on the reference cells, once per mesh (cell_shapes.h).
      cell_shapes = std::make_unique<CellShapes<dim>>();
      cell_shapes->reinit(mapping, dof_handler, QGauss<dim>(fe.degree + 1),
                          prm.fluid.supg ? update_hessians | update_inverse_jacobians :
                                           update_default);
      det_F_shapes = std::make_unique<CellShapes<dim>>();
      // det F is sampled at the Gauss points (those of cell_shapes) and at the Gauss-Lobatto
      // points of the same order (det_F_sample_points); these hold the second.
      det_F_shapes->reinit(mapping, dof_handler, QGaussLobatto<dim>(fe.degree + 1),
                           update_default);
      motion_shapes.reset();
      if (prm.mesh_motion.lobatto_quadrature)
        {
          motion_shapes = std::make_unique<CellShapes<dim>>();
          motion_shapes->reinit(mapping, dof_handler, QGaussLobatto<dim>(fe.degree + 2),
                                update_default);
        }
    }
    // The DoFs this process owns: a contiguous range (the distributed triangulation numbers
    // them process by process), and where every process's range starts; the state vectors
    // hold them and the ghosts of the cells this process owns.
    locally_owned_dofs = dof_handler.locally_owned_dofs();
    AssertThrow(locally_owned_dofs.is_contiguous(),
                ExcMessage("the DoFs a process owns must be a contiguous range"));
    DoFTools::extract_locally_relevant_dofs(dof_handler, locally_relevant_dofs);
    partitioner = std::make_shared<const Utilities::MPI::Partitioner>(
      locally_owned_dofs, locally_relevant_dofs, mpi_communicator);
    {
      const int first = locally_owned_dofs.n_elements() ? locally_owned_dofs.nth_index_in_set(0) : 0;
      owned_offsets = Utilities::MPI::all_gather(mpi_communicator, first);
      owned_counts  = Utilities::MPI::all_gather(mpi_communicator,
                                                static_cast<int>(locally_owned_dofs.n_elements()));
    }
    solution.reinit(partitioner);
    old_solution.reinit(partitioner);
    solution.update_ghost_values();
    old_solution.update_ghost_values();
    make_constraints();
    error_control.initialize(dof_handler, zero_constraints, partitioner, prm.time,
                             mpi_communicator); // its weights leave out the constrained DoFs

    number_canonically();

    // Each process enters the couplings of its own cells into the rows it holds (the rows
    // go to the processes that own them); the Windkessel outlets' couplings stay beside the
    // matrix (WindkesselOutlets::Coupling).
    outlets.setup(dof_handler, zero_constraints, locally_owned_dofs, partitioner,
                  [this](const types::material_id m) { return is_active(m); }, prm.output.verbose);
    const IndexSet        &rows = locally_relevant_dofs;
    DynamicSparsityPattern dsp(dof_handler.n_dofs(), dof_handler.n_dofs(), rows);
    DoFTools::make_sparsity_pattern(dof_handler, dsp, zero_constraints, false);
    if (prm.linear_solver.solver == "UMFPACK")
      {
        sparsity_pattern.copy_from(dsp);
        umfpack_matrix.reinit(sparsity_pattern);
      }
    else
      {
        if (n_ranks > 1)
          SparsityTools::distribute_sparsity_pattern(dsp, locally_owned_dofs, mpi_communicator,
                                                     rows);
        trilinos_matrix.reinit(locally_owned_dofs, locally_owned_dofs, dsp, mpi_communicator);
      }
    // A new pattern: the direct solver's symbolic analysis is for the old one.
    direct_solver.reset();
    direct_problem.reset();
    block_preconditioner.reset(); // its blocks' numbering and patterns are the old DoFs'
    have_factorization = false;
  }

  template <int dim>
  void
  FSIProblem<dim>::attach_manifolds(Triangulation<dim> &tria) const
  {
    // --- curved boundaries: faces on the cylinder follow a circle, also under refinement ---
    if (!prm.mesh.spherical_manifold_boundaries.empty())
      {
        Point<dim> center;
        for (unsigned int d = 0; d < dim; ++d)
          center[d] = prm.mesh.spherical_manifold_center[d];
        const std::set<types::boundary_id> curved(prm.mesh.spherical_manifold_boundaries.begin(),
                                                  prm.mesh.spherical_manifold_boundaries.end());
        for (const auto &cell : tria.active_cell_iterators())
          for (const auto &face : cell->face_iterators())
            if (face->at_boundary() && curved.count(face->boundary_id()))
              face->set_all_manifold_ids(1);
        tria.set_manifold(1, SphericalManifold<dim>(center));
      }
    // --- a tube: the wall's cells, and the lumen's faces on it, follow cylinders ---
    if (!prm.mesh.cylindrical_manifold_axis.empty())
      {
        if constexpr (dim != 3)
          throw ParameterError("Mesh/Cylindrical manifold axis",
                               "a cylindrical manifold needs a 3D mesh; this one is " +
                                 std::to_string(dim) + "D");
        else
          prm.mesh.attach_tube_manifolds(tria); // the entries checked, as in mesh_info
      }
  }

  template <int dim>
  void
  FSIProblem<dim>::locate_probes()
  {
    // Each process over the cells it owns: the cells whose box holds the point, and of
    // those whose reference cell holds it the lowest canonical index; over the processes,
    // the lowest of these owns the probe, so that one cell is chosen whatever the
    // distribution, even for a point on a face or vertex.
    constexpr std::uint64_t none = std::numeric_limits<std::uint64_t>::max();
    const unsigned int      n_probes = prm.output.probe_points.size();
    probe_cells.assign(n_probes, {});
    std::vector<std::uint64_t> lowest(n_probes, none);
    for (unsigned int k = 0; k < n_probes; ++k)
      {
        Point<dim> X;
        for (unsigned int d = 0; d < dim; ++d)
          X[d] = prm.output.probe_points[k][d];
        for (const auto &cell : triangulation.active_cell_iterators())
          {
            if (!cell->is_locally_owned())
              continue;
            BoundingBox<dim> box = cell->bounding_box();
            box.extend(1e-6 * box.side_length(0)); // curved faces bulge past the vertices
            if (!box.point_inside(X))
              continue;
            const std::uint64_t index = canonical_cell_index(*cell);
            if (index >= lowest[k])
              continue;
            try
              {
                const Point<dim> unit = mapping.transform_real_to_unit_cell(cell, X);
                if (GeometryInfo<dim>::is_inside_unit_cell(unit, 1e-10))
                  {
                    lowest[k]           = index;
                    probe_cells[k].cell = cell;
                    probe_cells[k].unit = GeometryInfo<dim>::project_to_unit_cell(unit);
                  }
              }
            catch (const typename Mapping<dim>::ExcTransformationFailed &)
              {} // far outside this cell
          }
      }
    std::vector<std::uint64_t> owner_index(lowest);
    AssertThrowMPI(MPI_Allreduce(MPI_IN_PLACE, owner_index.data(), n_probes, MPI_UINT64_T,
                                 MPI_MIN, mpi_communicator));
    for (unsigned int k = 0; k < n_probes; ++k)
      {
        probe_cells[k].owned = lowest[k] != none && lowest[k] == owner_index[k];
        if (owner_index[k] != none)
          continue;
        // In no process's cells: every process says so, with the whole mesh's extent.
        Point<dim> X, lower, upper;
        for (unsigned int d = 0; d < dim; ++d)
          {
            X[d]     = prm.output.probe_points[k][d];
            lower[d] = std::numeric_limits<double>::max();
            upper[d] = -std::numeric_limits<double>::max();
          }
        for (const auto &cell : triangulation.active_cell_iterators())
          if (cell->is_locally_owned())
            for (const unsigned int v : cell->vertex_indices())
              for (unsigned int d = 0; d < dim; ++d)
                {
                  lower[d] = std::min(lower[d], cell->vertex(v)[d]);
                  upper[d] = std::max(upper[d], cell->vertex(v)[d]);
                }
        for (unsigned int d = 0; d < dim; ++d)
          {
            lower[d] = Utilities::MPI::min(lower[d], mpi_communicator);
            upper[d] = Utilities::MPI::max(upper[d], mpi_communicator);
          }
        std::ostringstream msg;
        msg << "the point " << format_point(X) << " lies in no cell of the mesh, which spans "
            << format_point(lower) << " to " << format_point(upper)
            << " (holes, such as a rigid obstacle's, have no cells)";
        throw ParameterError("Output/Probe points", msg.str());
      }
  }

  template <int dim>
  void
  FSIProblem<dim>::make_constraints()
  {
    // Homogeneous constraints for Newton updates: Dirichlet data are put into the state
    // itself by apply_dirichlet(), so every update vanishes on Dirichlet boundaries.
    zero_constraints.clear();
    const FEValuesExtractors::Vector velocity(0), displacement(dim);
    for (const auto &be : prm.bc.velocity)
      VectorTools::interpolate_boundary_values(mapping, dof_handler, be.boundary_id,
                                               Functions::ZeroFunction<dim>(2 * dim + 1),
                                               zero_constraints, fe.component_mask(velocity));
    for (const auto &be : prm.bc.displacement)
      VectorTools::interpolate_boundary_values(mapping, dof_handler, be.boundary_id,
                                               Functions::ZeroFunction<dim>(2 * dim + 1),
                                               zero_constraints, fe.component_mask(displacement));
    // Inactive cells: their DoFs that no active cell shares are fixed at zero. Whether a
    // DoF is on an active cell, known where all its cells are here (the DoFs this process
    // owns) and taken from the owners for the ghosts (artificial cells have no DoFs).
    if (!inactive_materials.empty())
      {
        std::vector<types::global_dof_index> dofs(fe.n_dofs_per_cell());
        std::vector<unsigned char>           in_active(dof_handler.n_dofs(), 0);
        for (const auto &cell : dof_handler.active_cell_iterators())
          if (!cell->is_artificial() && is_active(cell->material_id()))
            {
              cell->get_dof_indices(dofs);
              for (const auto d : dofs)
                in_active[d] = 1;
            }
        share_owned_entries(in_active);
        for (const auto &cell : dof_handler.active_cell_iterators())
          if (!cell->is_artificial() && !is_active(cell->material_id()))
            {
              cell->get_dof_indices(dofs);
              for (const auto d : dofs)
                if (!in_active[d] && !zero_constraints.is_constrained(d))
                  zero_constraints.add_line(d);
            }
      }
    // Rigid solid materials: every velocity and displacement DoF of their cells is zero.
    if (!prm.solid.rigid_material_ids.empty())
      {
        const std::set<types::material_id> rigid(prm.solid.rigid_material_ids.begin(),
                                                 prm.solid.rigid_material_ids.end());
        std::vector<types::global_dof_index> dofs(fe.n_dofs_per_cell());
        for (const auto &cell : dof_handler.active_cell_iterators())
          if (!cell->is_artificial() && rigid.count(cell->material_id()))
            {
              cell->get_dof_indices(dofs);
              for (unsigned int i = 0; i < dofs.size(); ++i)
                if (fe.system_to_component_index(i).first < 2 * dim &&
                    !zero_constraints.is_constrained(dofs[i]))
                  zero_constraints.add_line(dofs[i]);
            }
      }
    zero_constraints.close();
  }

  template <int dim>
  void
  FSIProblem<dim>::apply_dirichlet(StateVector &state, const double t) const
  {
    const FEValuesExtractors::Vector velocity(0), displacement(dim);
    std::map<types::global_dof_index, double> values;
    for (const auto &be : prm.bc.velocity)
      {
        auto f = make_parser<dim>(be.components, 2 * dim + 1, 0, prm.bc.constants);
        f->set_time(t);
        VectorTools::interpolate_boundary_values(mapping, dof_handler, be.boundary_id, *f, values,
                                                 fe.component_mask(velocity));
      }
    for (const auto &be : prm.bc.displacement)
      {
        auto f = make_parser<dim>(be.components, 2 * dim + 1, dim, prm.bc.constants);
        f->set_time(t);
        VectorTools::interpolate_boundary_values(mapping, dof_handler, be.boundary_id, *f, values,
                                                 fe.component_mask(displacement));
      }
    // Owned and ghost entries alike, each process those it holds: the same values, so the
    // ghosts stay current.
    for (const auto &[i, v] : values)
      if (locally_relevant_dofs.is_element(i))
        state[i] = load_factor * v;
    // Rigid materials (and any other homogeneous constraint without boundary data) stay zero.
    for (const auto &line : zero_constraints.get_lines())
      if (values.count(line.index) == 0 && locally_relevant_dofs.is_element(line.index))
        state[line.index] = 0.;
  }

  template <int dim>
  void
  FSIProblem<dim>::set_time(const double t, const double t_old, const double theta_in)
  {
    time     = t;
    time_old = t_old;
    theta    = theta_in;
    // Body forces at both time levels, set here (serially) so that assembly threads only read.
    for (unsigned int m = 0; m < 2; ++m)
      {
        body_force[m][0]->set_time(t);
        body_force[m][1]->set_time(t_old);
        if (body_force_constant[m])
          for (unsigned int level = 0; level < 2; ++level)
            for (unsigned int d = 0; d < dim; ++d)
              body_force_value[m][level][d] = body_force[m][level]->value(Point<dim>(), d);
      }
  }

  template <int dim>
  Tensor<1, dim>
  FSIProblem<dim>::body_force_at(const unsigned int kind, const unsigned int level,
                                 const Point<dim> &X) const
  {
    if (body_force_constant[kind])
      return body_force_value[kind][level];
    Tensor<1, dim> f;
    for (unsigned int d = 0; d < dim; ++d)
      f[d] = body_force[kind][level]->value(X, d);
    return f;
  }


  template <int dim>
  void
  FSIProblem<dim>::number_canonically()
  {
    // A DoF's canonical index: the number of first appearances before its own, over the
    // cells in canonical order (canonical_cell_index()) and their local DoFs in order. What
    // a process keeps is per cell it holds (own, ghost, artificial: those of the coarse mesh)
    // and per DoF it owns, never per cell or DoF of the whole mesh.
    constexpr std::uint64_t none    = std::numeric_limits<std::uint64_t>::max();
    const unsigned int      n       = fe.n_dofs_per_cell();
    const unsigned int      words   = (n + 63) / 64; // a bit per local DoF of a cell
    const unsigned int      n_cells = triangulation.n_active_cells(); // this process's
    const auto              n_owned = locally_owned_dofs.n_elements();
    const auto              first   = owned_offsets[this_rank];
    // The indices are distinct (and the order that of the serially refined mesh) when all
    // active cells are on one level, as under global refinement.
    const int level = static_cast<int>(triangulation.n_global_levels()) - 1;
    std::vector<std::uint64_t> canonical(n_cells, none); // per cell held, own and ghost
    for (const auto &cell : triangulation.active_cell_iterators())
      if (!cell->is_artificial())
        {
          AssertThrow(cell->level() == level,
                      ExcMessage("the canonical numbering needs a globally refined mesh"));
          canonical[cell->active_cell_index()] = canonical_cell_index(*cell);
        }

    // (a) The first appearance of each DoF this process owns: the lowest (cell, local DoF)
    // over the cells around it, which are all this process's own or ghosts.
    std::vector<std::uint64_t>           key_cell(n_owned, none); // canonical index
    std::vector<unsigned int>            key_local(n_owned), key_i(n_owned);
    std::vector<types::global_dof_index> dofs(n);
    for (const auto &cell : dof_handler.active_cell_iterators())
      if (!cell->is_artificial())
        {
          const std::uint64_t c = canonical[cell->active_cell_index()];
          cell->get_dof_indices(dofs);
          for (unsigned int i = 0; i < n; ++i)
            if (locally_owned_dofs.is_element(dofs[i]))
              {
                const auto j = dofs[i] - first;
                if (c < key_cell[j] || (c == key_cell[j] && i < key_i[j]))
                  {
                    key_cell[j]  = c;
                    key_local[j] = cell->active_cell_index();
                    key_i[j]     = i;
                  }
              }
        }
    // Which local DoFs of each cell held are first appearances: this process's DoFs', and
    // on its own cells, after (b), every process's.
    std::vector<std::uint64_t> is_first(std::size_t(n_cells) * words, 0);
    for (std::size_t j = 0; j < n_owned; ++j)
      {
        AssertThrow(key_cell[j] != none, ExcMessage("a DoF on no cell"));
        is_first[std::size_t(key_local[j]) * words + key_i[j] / 64] |= std::uint64_t(1)
                                                                       << (key_i[j] % 64);
      }

    // (b) The bits set on ghost cells, to the cells' owners: per cell its canonical index
    // and bits; the owner finds the cell from the coarse cell down its child numbers.
    const auto cell_of = [&](std::uint64_t index) {
      std::uint64_t scale = 1;
      for (int l = 0; l < level; ++l)
        scale *= GeometryInfo<dim>::max_children_per_cell;
      typename Triangulation<dim>::cell_iterator cell(&triangulation, 0, index / scale);
      for (int l = level; l > 0; --l)
        {
          index %= scale;
          scale /= GeometryInfo<dim>::max_children_per_cell;
          cell = cell->child(index / scale);
        }
      AssertThrow(cell->is_active() && cell->is_locally_owned(),
                  ExcMessage("a ghost cell's bits sent to a process that does not own it"));
      return cell->active_cell_index();
    };
    if (n_ranks > 1)
      {
        std::map<unsigned int, std::vector<std::uint64_t>> to_owners;
        for (const auto &cell : triangulation.active_cell_iterators())
          if (cell->is_ghost())
            {
              const std::uint64_t *bits = &is_first[std::size_t(cell->active_cell_index()) * words];
              if (std::none_of(bits, bits + words, [](const std::uint64_t w) { return w != 0; }))
                continue;
              auto &message = to_owners[cell->subdomain_id()];
              message.push_back(canonical[cell->active_cell_index()]);
              message.insert(message.end(), bits, bits + words);
            }
        for (const auto &[from, message] : Utilities::MPI::some_to_some(mpi_communicator, to_owners))
          {
            (void)from;
            AssertThrow(message.size() % (words + 1) == 0, ExcMessage("a garbled message"));
            for (std::size_t k = 0; k < message.size(); k += words + 1)
              {
                const unsigned int local = cell_of(message[k]);
                for (unsigned int w = 0; w < words; ++w)
                  is_first[std::size_t(local) * words + w] |= message[k + 1 + w];
              }
          }
      }

    // (c) The first appearances before each own cell. This process's cells in canonical
    // order, in runs of consecutive indices: no other cell lies inside a run, so the
    // appearances before a run are those of the runs (of all processes) before it, and
    // every process has the runs of all (few: p4est's parts are contiguous within a coarse
    // cell, so a part has about a run per coarse cell it has, and not more in all than
    // there are coarse cells and processes; correct for any partition).
    const auto count_of = [&](const unsigned int local) {
      unsigned int count = 0;
      for (unsigned int w = 0; w < words; ++w)
        count += __builtin_popcountll(is_first[std::size_t(local) * words + w]);
      return count;
    };
    std::vector<std::pair<std::uint64_t, unsigned int>> own; // (canonical index, local index)
    for (const auto &cell : triangulation.active_cell_iterators())
      if (cell->is_locally_owned())
        own.emplace_back(canonical[cell->active_cell_index()], cell->active_cell_index());
    std::sort(own.begin(), own.end());
    std::vector<std::uint64_t> runs; // (first index, last index, first appearances) each
    for (const auto &[index, local] : own)
      {
        if (runs.empty() || runs[runs.size() - 2] + 1 != index)
          runs.insert(runs.end(), {index, index, 0});
        else
          runs[runs.size() - 2] = index;
        runs.back() += count_of(local);
      }
    std::vector<std::pair<std::uint64_t, std::uint64_t>> all_runs; // (first index, count)
    for (const auto &part : Utilities::MPI::all_gather(mpi_communicator, runs))
      for (std::size_t r = 0; r < part.size(); r += 3)
        all_runs.emplace_back(part[r], part[r + 2]);
    std::sort(all_runs.begin(), all_runs.end());
    std::vector<std::uint64_t> before_run(all_runs.size() + 1, 0);
    for (std::size_t r = 0; r < all_runs.size(); ++r)
      before_run[r + 1] = before_run[r] + all_runs[r].second;
    AssertThrow(before_run.back() == dof_handler.n_dofs(),
                ExcMessage("the canonical numbering missed DoFs"));
    std::vector<std::uint64_t> before_cell(n_cells, none); // per cell held, own and ghost
    {
      std::uint64_t before = 0, run_end = none;
      for (const auto &[index, local] : own)
        {
          if (run_end == none || run_end + 1 != index) // a run begins
            {
              const auto r = std::lower_bound(all_runs.begin(), all_runs.end(),
                                              std::make_pair(index, std::uint64_t(0))) -
                             all_runs.begin();
              AssertThrow(r < static_cast<std::ptrdiff_t>(all_runs.size()) &&
                            all_runs[r].first == index,
                          ExcMessage("a run of this process's cells missing"));
              before = before_run[r];
            }
          run_end            = index;
          before_cell[local] = before;
          before += count_of(local);
        }
    }

    // (d) Each own cell's first appearances before it and its bits, to its ghost copies.
    if (n_ranks > 1)
      {
        using Data = std::vector<std::uint64_t>;
        using Iterator = typename parallel::distributed::Triangulation<dim>::active_cell_iterator;
        const std::function<std_cxx17::optional<Data>(const Iterator &)> pack =
          [&](const Iterator &cell) -> std_cxx17::optional<Data> {
          const std::size_t local = cell->active_cell_index();
          Data              data(1 + words);
          data[0] = before_cell[local];
          std::copy(&is_first[local * words], &is_first[local * words] + words, data.begin() + 1);
          return data;
        };
        const std::function<void(const Iterator &, const Data &)> unpack =
          [&](const Iterator &cell, const Data &data) {
            AssertThrow(data.size() == 1 + words, ExcMessage("a garbled message"));
            const std::size_t local = cell->active_cell_index();
            before_cell[local]      = data[0];
            std::copy(data.begin() + 1, data.end(), &is_first[local * words]);
          };
        GridTools::exchange_cell_data_to_ghosts<Data, parallel::distributed::Triangulation<dim>>(
          triangulation, pack, unpack);
      }

    // (e) Each owned DoF's number: the first appearances before its own.
    std::vector<types::global_dof_index> owned_canonical(n_owned);
    for (std::size_t j = 0; j < n_owned; ++j)
      {
        const std::size_t local = key_local[j];
        const unsigned int i    = key_i[j];
        AssertThrow(before_cell[local] != none, ExcMessage("a ghost cell without its numbers"));
        std::uint64_t index = before_cell[local];
        for (unsigned int w = 0; w < i / 64; ++w)
          index += __builtin_popcountll(is_first[local * words + w]);
        if (i % 64 != 0)
          index += __builtin_popcountll(is_first[local * words + i / 64] &
                                        ((std::uint64_t(1) << (i % 64)) - 1));
        owned_canonical[j] = index;
      }
    checkpoint_file = CheckpointFile(mpi_communicator, partitioner, owned_canonical);
  }

  template <int dim>
  void
  FSIProblem<dim>::share_owned_entries(std::vector<unsigned char> &per_dof) const
  {
    AssertDimension(per_dof.size(), dof_handler.n_dofs());
    if (n_ranks > 1)
      AssertThrowMPI(MPI_Allgatherv(MPI_IN_PLACE, 0, MPI_DATATYPE_NULL, per_dof.data(),
                                    owned_counts.data(), owned_offsets.data(),
                                    MPI_UNSIGNED_CHAR, mpi_communicator));
  }

  template FSIProblem<2>::FSIProblem(const parameters::All &, ExtraSources<2>);
  template void FSIProblem<2>::set_state(const StateVector &, const StateVector &);
  template FSIProblem<2>::~FSIProblem();
  template void FSIProblem<2>::read_mesh();
  template void FSIProblem<2>::setup();
  template void FSIProblem<2>::make_constraints();
  template void FSIProblem<2>::attach_manifolds(Triangulation<2> &) const;
  template void FSIProblem<2>::locate_probes();
  template void FSIProblem<2>::apply_dirichlet(StateVector &, double) const;
  template void FSIProblem<2>::set_time(double, double, double);
  template Tensor<1, 2> FSIProblem<2>::body_force_at(unsigned int, unsigned int, const Point<2> &) const;
  template void FSIProblem<2>::number_canonically();
  template void FSIProblem<2>::share_owned_entries(std::vector<unsigned char> &) const;
  template FSIProblem<3>::FSIProblem(const parameters::All &, ExtraSources<3>);
  template void FSIProblem<3>::set_state(const StateVector &, const StateVector &);
  template FSIProblem<3>::~FSIProblem();
  template void FSIProblem<3>::read_mesh();
  template void FSIProblem<3>::setup();
  template void FSIProblem<3>::make_constraints();
  template void FSIProblem<3>::attach_manifolds(Triangulation<3> &) const;
  template void FSIProblem<3>::locate_probes();
  template void FSIProblem<3>::apply_dirichlet(StateVector &, double) const;
  template void FSIProblem<3>::set_time(double, double, double);
  template Tensor<1, 3> FSIProblem<3>::body_force_at(unsigned int, unsigned int, const Point<3> &) const;
  template void FSIProblem<3>::number_canonically();
  template void FSIProblem<3>::share_owned_entries(std::vector<unsigned char> &) const;
} // namespace aortic
