// The monolithic ALE fluid-structure problem of Schussnig, Pacheco, Fries (2019): unknowns (v, u, p) on the whole
// reference domain, Q_k^dim x Q_k^dim x P_{k-1}^disc, fluid and solid told apart by the
// material id of each cell.
#pragma once

#include <aortic/checkpoint_file.h>
#include <aortic/parameters.h>
#include <aortic/rupture.h> // rupture branch
#include <aortic/state_vector.h>
#include <aortic/step_error_control.h>
#include <aortic/step_table.h>
#include <aortic/windkessel_outlets.h>

#include <deal.II/base/function.h>
#include <deal.II/base/index_set.h>
#include <deal.II/base/mpi.h>
#include <deal.II/base/partitioner.h>
#include <deal.II/base/timer.h>
#include <deal.II/distributed/tria.h>
#include <deal.II/dofs/dof_handler.h>
#include <deal.II/fe/fe_system.h>
#include <deal.II/fe/mapping_q.h>
#include <deal.II/grid/tria.h>
#include <deal.II/lac/full_matrix.h>
#include <deal.II/lac/affine_constraints.h>
#include <deal.II/lac/dynamic_sparsity_pattern.h>
#include <deal.II/lac/sparse_direct.h>
#include <deal.II/lac/sparse_matrix.h>
#include <deal.II/lac/sparsity_pattern.h>
#include <deal.II/lac/trilinos_solver.h>
#include <deal.II/lac/trilinos_sparse_matrix.h>
#include <deal.II/lac/vector.h>

#include <fstream>
#include <functional>
#include <memory>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

namespace aortic
{
  /** det F <= 0 somewhere: the ALE map (or the solid) has inverted. */
  class MeshInversion : public std::runtime_error
  {
  public:
    using std::runtime_error::runtime_error;
  };

  /** Newton did not converge; the message holds time, iteration and residual history. */
  class NewtonFailure : public std::runtime_error
  {
  public:
    explicit NewtonFailure(const std::string &what, const std::string &inversion = "")
      : std::runtime_error(what)
      , inversion(inversion)
    {}
    /** Where the mesh inverted, when that is why Newton failed (every line-search step
     *  inverted it); empty otherwise. A caller that gives up turns it into a MeshInversion. */
    std::string inversion;
  };

  /** Newton met a residual, an update or a state that is not finite (NaN or infinite):
   *  a Newton failure (a smaller step may avoid it), said apart when the run gives up. */
  class NonFiniteState : public NewtonFailure
  {
  public:
    using NewtonFailure::NewtonFailure;
  };

  /** SIGTERM or SIGINT arrived: the run finished its step, wrote a checkpoint (when it can
   *  restart) and stopped; the message says after which step and how to go on. */
  class RunInterrupted : public std::runtime_error
  {
  public:
    using std::runtime_error::runtime_error;
  };

  /**
   * Extra source terms, used by manufactured solutions (all optional). Each is a function of
   * the reference point X [m] and time t [s]; they enter the weak form as
   *   -(f_v, psi_v) - (g_p, psi_p)_f - (g_u, psi_u) - <h, psi_v>_{boundary}.
   */
  template <int dim>
  struct ExtraSources
  {
    /** Momentum source per reference volume [N/m^3], fluid and solid. */
    std::function<dealii::Tensor<1, dim>(const dealii::Point<dim> &, double)> momentum;
    /** Source of the incompressibility row [1/s], fluid. */
    std::function<double(const dealii::Point<dim> &, double)> mass;
    /** Source of the displacement rows (mesh motion in fluid [m^-1 alpha_u], kinematics in
     * solid [m/s]). */
    std::function<dealii::Tensor<1, dim>(const dealii::Point<dim> &, double, bool fluid)> displacement;
    /** Boundary traction per reference area [N/m^2] on the given boundary with reference
     * outward normal N; applied on boundaries in @p traction_boundaries. */
    std::function<dealii::Tensor<1, dim>(const dealii::Point<dim> &, double,
                                         const dealii::Tensor<1, dim> &)>
                                         traction;
    std::set<dealii::types::boundary_id> traction_boundaries;
  };

  /** What the table reports about one state. */
  template <int dim>
  struct Functionals
  {
    double min_J_fluid = 0, min_J_solid = 0; // 1
    double p_min = 0, p_max = 0;             // Pa
    double v_max = 0;                        // m/s
    std::vector<dealii::Tensor<1, dim>> probe_displacement; // m
    std::vector<double>                 probe_pressure;     // Pa (0 in a solid)
    dealii::Tensor<1, dim>              force; // N/m (2D), N (3D): drag = force[0], lift = force[1]
  };

  /** The energy terms of one state (Output/Energy balance); 2D: per unit depth. */
  struct EnergyTerms
  {
    double kinetic = 0;     // J/m: rho/2 |v|^2 over fluid (current configuration) and solid
    double elastic = 0;     // J/m: St. Venant-Kirchhoff strain energy, foundation and support springs
    double dissipation = 0; // W/m: 2 mu eps:eps in the fluid, the wall's and support's dashpots
    double inlet_power = 0; // W/m: (sigma n) . v - rho/2 |v|^2 v . n (n outward) through the
                            // Dirichlet-velocity boundaries: what the outside puts in
    double outlet_power = 0; // W/m: the same through the do-nothing boundaries (< 0: out)
  };

  struct NewtonInfo
  {
    unsigned int        iterations         = 0;
    unsigned int        jacobian_builds    = 0;
    unsigned int        load_steps         = 1; // steady solves: load continuation steps
    unsigned int        linear_iterations  = 0; // FGMRES: Krylov iterations of all solves
    double              initial_residual   = 0;
    double              final_residual     = 0;
    std::vector<double> history;
  };

  namespace internal
  {
    struct CellCoefficients; // fsi_internal.h
    struct BlockPreconditioner; // fsi_iterative.cc
    template <int dim, typename Number>
    struct PointResidual;
    template <int dim, typename Number>
    struct PointState;
    template <int dim>
    struct OldPoint;
    template <int dim>
    struct OldLevel;
    template <int dim>
    class CellShapes;
  } // namespace internal

  template <int dim>
  class FSIProblem
  {
  public:
    /** The problem of @p prm; @p sources adds known forcing to the weak form (manufactured
     *  solutions), none by default. */
    explicit FSIProblem(const parameters::All &prm, ExtraSources<dim> sources = {});
    ~FSIProblem();

    /** Read the mesh named in the parameters into the reference mesh. */
    void
    read_mesh();

    /** Before setup(): the reference mesh, read by read_mesh() or filled here by the caller
     *  (material and boundary ids from aortic/tags.h), whole on every process. setup()
     *  makes it the coarse mesh of the distributed triangulation, in the same order, which
     *  p4est then refines; from then on this is the distributed triangulation. */
    dealii::Triangulation<dim> &
    get_triangulation()
    {
      return distributed() ? static_cast<dealii::Triangulation<dim> &>(triangulation) : reference_mesh;
    }

    /**
     * Check the parameters against the mesh (every material classified, every boundary in the
     * parameters present), attach manifolds, distribute DoFs, build sparsity and the
     * constraints. Call after read_mesh() or after filling get_triangulation().
     *
     * The mesh as read becomes the coarse mesh of a distributed triangulation (p4est), which
     * refines it Mesh/Global refinements times: on N MPI processes (mpirun -np N) each owns a
     * part of the refined cells in p4est's space-filling order, assembles them and owns a
     * contiguous range of the DoFs; the Jacobian is a distributed matrix factorised by MUMPS
     * on all processes. A process holds only its own cells, the ghost cells around them and
     * the coarse cells elsewhere (artificial); the state vectors hold its own DoFs and, as
     * ghosts, those of the ghost cells. What decides the run (norms, functionals, rupture)
     * is reduced over the processes, so that all take the same decisions. A cell's identity
     * over the processes is canonical_cell_index() (aortic/mesh.h), not its active cell
     * index, which is this process's own.
     */
    void
    setup();

    /** Steady problem: one Newton solve at t = End time (for time-dependent data). */
    NewtonInfo
    solve_steady();

    /** Full run per the parameters (steady or transient) with table and snapshots. */
    void
    run();

    /** The wall time of each part so far, as timing.txt in the output directory: one row
     *  per part (assembly:residual, assembly:Jacobian, linear:factorization, linear:solve,
     *  ...) with its number of calls [1] and total wall time [s]; and resources.txt: the
     *  processes, cells, DoFs, the peak resident memory [MB] of the largest process and of
     *  all, and the FGMRES iterations. Collective: every process calls it. */
    void
    write_timing() const;

    /**
     * What a checkpoint must have been written with to be continued: every parameter that
     * shapes the solution (the caller leaves out what does not, such as Time/End time and
     * Output). Empty: checkpoints are neither written nor read.
     */
    std::string parameter_fingerprint;
    /**
     * run() continues from checkpoint.bin in the output directory when it exists and was
     * written with the same fingerprint; otherwise it starts at t = 0 and says why.
     */
    bool restart = false;

    /** Residual (constrained rows zeroed), returns its l2 norm. Throws MeshInversion. */
    double
    assemble_residual(const StateVector &state, StateVector &residual);

    /** Jacobian of the residual at @p state by automatic differentiation (Sacado). */
    void
    assemble_jacobian(const StateVector &state);

    /** dst = J src with the Jacobian of the last assemble_jacobian() (constrained rows and
     *  columns zero but for the diagonal), as a Krylov solver or a check applies it: the
     *  cells' matrix and the Windkessel outlets' rank-one couplings. Collective. */
    void
    jacobian_vmult(const StateVector &src, StateVector &dst) const;

    Functionals<dim>
    compute_functionals(const StateVector &state) const;
    /** The energy terms of @p state (fsi_energy.cc): its energy balance, d/dt (kinetic +
     *  elastic) = inlet_power + outlet_power - dissipation, up to the discretisation. */
    EnergyTerms
    compute_energy(const StateVector &state) const;

    /** Snapshot of @p state into the output directory (VTU + entry in the PVD). */
    void
    write_snapshot(const StateVector &state, double time, const std::string &name);

    /** Set the time levels: the new step runs from t_old to t with implicitness theta. */
    void
    set_time(double t, double t_old, double theta);

    /** Set Dirichlet values of time t in @p state. */
    void
    apply_dirichlet(StateVector &state, double t) const;

    /**
     * One theta-scheme step from t_old (the current solution) to t. Newton starts from the
     * linear extrapolation of the last two levels (falling back to the old level where that
     * would invert the mesh).
     */
    NewtonInfo
    do_time_step(double t_old, double t, double theta, double reference_residual = 0.);

    /** Newton from the current @p solution; @p context names the solve in messages. */
    NewtonInfo
    solve_newton(const std::string &context, double reference_residual = 0.);

    unsigned int
    n_dofs() const
    {
      return dof_handler.n_dofs();
    }

    /** The number of MPI processes the problem is distributed over, and whether this one is
     *  the first (rank 0), which alone writes the table, checkpoints and messages. */
    unsigned int
    n_processes() const
    {
      return n_ranks;
    }
    bool
    is_root() const
    {
      return this_rank == 0;
    }

    /** The state at t (current iterate during Newton) and at t_old. */
    const StateVector &
    get_solution() const
    {
      return solution;
    }
    const StateVector &
    get_old_solution() const
    {
      return old_solution;
    }
    /** A vector in the layout of the states, zero (ghosts included). */
    StateVector
    make_state_vector() const
    {
      return StateVector(partitioner);
    }
    /** Replace both time levels (a prescribed initial state); the Jacobian is invalidated. */
    void
    set_state(const StateVector &new_solution, const StateVector &new_old);

    const parameters::All &
    get_parameters() const
    {
      return prm;
    }
    const dealii::FESystem<dim> &
    get_fe() const
    {
      return fe;
    }
    const dealii::MappingQ<dim> &
    get_mapping() const
    {
      return mapping;
    }
    const dealii::DoFHandler<dim> &
    get_dof_handler() const
    {
      return dof_handler;
    }
    /** Wall time per part (assembly, factorisation, ...) so far. */
    const dealii::TimerOutput &
    get_timer() const
    {
      return timer;
    }

    /** Per DoF, 1 / the tolerance that an adaptive step's local error is measured against
     *  (Time/Velocity tolerance [m/s], Displacement tolerance [m]; set in setup()): 0 for the
     *  pressure and for the DoFs the constraints fix (Dirichlet data, hanging nodes), whose
     *  values are data, not the step's error. */
    const StateVector &
    get_error_weights() const
    {
      return error_control.weights();
    }

    /** Fluid, solid or converted, per active cell (set in setup()); assembly reads this. */
    const CellStates<dim> &
    get_cell_states() const
    {
      return cell_states;
    }

    /**
     * Rupture by cell conversion at time t [s]: convert the failed solid cells of the failure zones, give their
     * pressure unknowns in @p solution start values (v and u are kept) and invalidate the
     * Jacobian. Returns the number of cells converted by this call.
     */
    unsigned int
    convert_failed_cells(double t);

    /** The failure measure and index of this process's cells at @p state (Rupture/Failure
     *  criteria). Collective. */
    typename FailureCriteria<dim>::Field
    failure_field(const StateVector &state) const;
    /** Rupture computed from the solution: convert @p cells (canonical_cell_index(), the
     *  same list on every process) at time t [s], start their pressure unknowns in
     *  @p solution and invalidate the Jacobian. */
    void
    convert_cells(const std::vector<std::uint64_t> &cells, double t);

    /** What one Windkessel outlet (Boundary conditions/Windkessel, in its order) has at a
     *  state: the volume flux out through it Q [m^2/s in 2D, m^3/s in 3D], the pressure it
     *  applies p_out = P_c + R_p Q [Pa] (times the start-up ramp) and the distal pressure
     *  P_c [Pa]. */
    using OutletState = typename WindkesselOutlets<dim>::State;
    /** The outlets at the current solution, P_c as the step to it left it. */
    std::vector<OutletState>
    outlet_states() const
    {
      return outlets.states(solution, old_solution, clock());
    }

  private:
    parameters::All                      prm;
    const ExtraSources<dim>              sources;
    const MPI_Comm                       mpi_communicator;
    const unsigned int                   n_ranks, this_rank;
    /** The mesh as read (or filled by the caller), until setup() makes it the coarse mesh
     *  of the distributed triangulation and releases it. */
    dealii::Triangulation<dim>           reference_mesh;
    /** The p4est forest whose coarse mesh is the mesh as read, refined by p4est (Mesh/Global
     *  refinements): each process holds the cells it owns (a part in p4est's space-filling
     *  order), the ghost layer around them and, elsewhere, artificial cells of the coarse
     *  mesh only, so n_active_cells() and active_cell_index() are this process's own (a
     *  cell's identity over the processes is canonical_cell_index(), aortic/mesh.h); it has
     *  the DoFs of its own cells and of the ghost cells only. */
    dealii::parallel::distributed::Triangulation<dim> triangulation;
    /** Whether setup() has made the distributed triangulation (it is empty until then). */
    bool
    distributed() const
    {
      return triangulation.n_levels() > 0;
    }
    /** The manifolds of the parameters on @p tria (by its geometry): curved boundaries, and
     *  the tube's cylinders. */
    void
    attach_manifolds(dealii::Triangulation<dim> &tria) const;
    /** Per probe point (Output/Probe points), set in setup(): whether this process owns
     *  the cell the point lies in (of the cells around a point on a face or vertex, the one
     *  of lowest canonical_cell_index(), which one process owns whatever the distribution),
     *  and on that process the cell and the point's position in its reference cell. */
    struct ProbeCell
    {
      bool                                                      owned = false;
      typename dealii::Triangulation<dim>::active_cell_iterator cell;
      dealii::Point<dim>                                        unit;
    };
    std::vector<ProbeCell> probe_cells;
    /** probe_cells, or a ParameterError (on every process) naming a point outside the mesh. */
    void
    locate_probes();
    dealii::FESystem<dim>                fe;
    dealii::MappingQ<dim>                mapping;
    dealii::DoFHandler<dim>              dof_handler;
    StateVector                          solution;     // current iterate / state at t, ghosted
    StateVector                          old_solution; // state at t_old, ghosted
    dealii::TimerOutput                  timer;
    /** The DoFs this process owns (a contiguous range), those its cells touch (owned and
     *  ghosts), the layout of the state vectors over them, and per process the first DoF and
     *  number it owns (share_owned_entries()). */
    dealii::IndexSet                     locally_owned_dofs, locally_relevant_dofs;
    std::shared_ptr<const dealii::Utilities::MPI::Partitioner> partitioner;
    std::vector<int>                     owned_offsets, owned_counts;
    /** The checkpoint's file, whose vectors keep each DoF at its index in the order of the
     *  cells and their local DoFs (first appearance), which does not depend on the process
     *  count (number_canonically(), in setup()). */
    CheckpointFile                       checkpoint_file;
    /** The canonical index of each DoF this process owns, and checkpoint_file made for it:
     *  the number of first appearances before the DoF's own, over the cells in
     *  canonical_cell_index() order and their local DoFs in order. Each process keeps data
     *  of its own cells, its ghost cells and the coarse cells only. Collective. */
    void
    number_canonically();
    /** A flag or small number per DoF (in the DoF numbering), set by each process on its
     *  own and ghost cells: every entry from the DoF's owner, on every process (those
     *  that number DoFs globally need them alike). Collective. */
    void
    share_owned_entries(std::vector<unsigned char> &per_dof) const;
    std::set<dealii::types::material_id> fluid_materials, solid_materials, inactive_materials;
    /** Fluid, solid or converted, per active cell. */
    CellStates<dim>                      cell_states;
    /** Failure computed from the solution (Rupture/Failure criteria). */
    FailureCriteria<dim>                 failure_criteria;
    /** After @p n cells converted at t [s] (over all processes; @p converted those of this
     *  process's own and ghost cells): their start pressure, the Jacobian invalidated. */
    void
    started_conversion(const std::vector<unsigned int> &converted, unsigned int n, double t,
                       const char *cause);
    /** At the end of a step of size h [s] to t [s]: the damage of the step, and the cells
     *  that fail by the criteria and convert now; empty with @p repeat set when more than
     *  Maximum conversions per step would and the step can be cut (Time/Step cut factor)
     *  above Time/Minimum time step (the caller restores the cell states, damage too). */
    std::vector<std::uint64_t>
    admitted_failures(double t, double h, bool &repeat);

    bool
    is_active(const dealii::types::material_id m) const
    {
      return inactive_materials.count(m) == 0;
    }

    bool
    is_fluid(const dealii::types::material_id m) const
    {
      return fluid_materials.count(m) > 0;
    }

    /** Whether a cell obeys the fluid equations now: fluid material, or converted. */
    template <typename CellIterator>
    bool
    is_fluid_cell(const CellIterator &cell) const
    {
      return cell_states.is_fluid(cell->active_cell_index());
    }

    struct ScratchData;
    struct CopyData;

    template <typename Number>
    void
    cell_residual(ScratchData &scratch, const std::vector<Number> &local,
                  std::vector<Number> &residual, bool force_mode) const;
    /** cell_residual's mesh-motion term at the Gauss-Lobatto points (Mesh motion/Quadrature). */
    template <typename Number>
    void
    mesh_motion_at_lobatto_points(ScratchData &scratch, const std::vector<Number> &local,
                                  std::vector<Number> &residual,
                                  const internal::CellCoefficients &c, double u_row_scale) const;
    /** cell_residual's SUPG term at quadrature point @p q of a fluid cell (Fluid/Convection
     *  stabilization), added to the point's residual @p r. */
    template <typename Number>
    void
    streamline_stabilization(ScratchData &scratch, unsigned int q, const std::vector<Number> &local,
                             const internal::CellCoefficients &c,
                             const internal::PointState<dim, Number> &st,
                             const internal::OldPoint<dim> &old,
                             const dealii::Tensor<2, dim, Number> &F, const Number &J,
                             const dealii::Tensor<1, dim> &f_new, const dealii::Tensor<1, dim> &f_old,
                             internal::PointResidual<dim, Number> &r) const;
    /** The old level at scratch.cell's quadrature points: computed once per step and cell,
     *  and again only when the cell's old state or kind has changed since. */
    const std::vector<internal::OldPoint<dim>> &
    old_level(ScratchData &scratch) const;
    /** The body force [m/s^2] of fluid (kind 0) or solid (1) cells at the reference point
     *  @p X at time (level 0) or time_old (1), before the load factor. */
    dealii::Tensor<1, dim>
    body_force_at(unsigned int kind, unsigned int level, const dealii::Point<dim> &X) const;
    /** cell_residual's manufactured sources at the reference point X [m]. */
    template <typename Number>
    void
    add_sources(const dealii::Point<dim> &X, bool fluid, const internal::CellCoefficients &c,
                internal::PointResidual<dim, Number> &r) const;
    /** cell_residual's boundary terms: the do-nothing correction, prescribed tractions. */
    template <typename Number>
    void
    boundary_terms(ScratchData &scratch, const std::vector<Number> &local,
                   std::vector<Number> &residual, const internal::CellCoefficients &c) const;
    /** Scratch data on @p cell: values, cell, fluid or solid, its DoFs, the old state. */
    void
    begin_cell(ScratchData &scratch,
               const typename dealii::DoFHandler<dim>::active_cell_iterator &cell,
               std::vector<dealii::types::global_dof_index> &dofs) const;
    /** Smallest det F over the det F sample points of scratch.cell, into scratch.min_J. */
    void
    cell_min_J(ScratchData &scratch, const std::vector<double> &local) const;

    /** What a line search found: whether a step decreased the residual (or passed the
     *  natural monotonicity test), whether any step was admissible, the step taken and its
     *  residual norm, and the last trial's inversion message. */
    struct LineSearch
    {
      bool        decreased  = false;
      bool        admissible = false;
      double      step       = 1.;
      double      trial_norm = 0.;
      std::string inversion;
    };
    /** Backtracking along -@p update from the solution, whose residual norm is @p norm: the
     *  step's state and residual in @p trial and @p trial_residual. */
    LineSearch
    line_search(const StateVector &update, double norm, StateVector &trial,
                StateVector &trial_residual);

    /** Factorizes the cells' matrix A of the Jacobian (or builds its preconditioner), and
     *  with Windkessel outlets A^-1 of each outlet's load and the capacitance matrix of the
     *  Woodbury identity (WindkesselOutlets::Coupling). */
    void
    factorize();
    /** x = J^-1 rhs: A's factorization with the Woodbury correction for the outlets, and
     *  iterative refinement; or FGMRES. */
    void
    solve_linear(const StateVector &rhs, StateVector &x);
    /** out = A^-1 r with the factorization at hand (A: the cells' matrix alone). */
    void
    apply_factorization(const StateVector &r, StateVector &out);
    /** The outlets' coupling's A^-1 l_k and C^-1, after A's factorization. */
    void
    factorize_outlet_coupling();
    // --- the iterative solver (fsi_iterative.cc), Linear solver/Solver = FGMRES ---
    std::unique_ptr<internal::BlockPreconditioner> block_preconditioner;
    /** Krylov iterations of all FGMRES solves so far [1]. */
    unsigned long linear_iterations = 0;
    /** How far the last FGMRES solve fell short of Linear solver/Tolerance (empty: it
     *  reached it), for Newton's failure report: a poor direction then names its cause. */
    std::string linear_shortfall;
    /** The preconditioner of the current Jacobian (in place of its factorization). */
    void
    build_block_preconditioner();
    /** x = J^-1 rhs by FGMRES to Linear solver/Tolerance. */
    void
    solve_iterative(const StateVector &rhs, StateVector &x);

    void
    make_constraints();
    // --- the Windkessel outlets (aortic/windkessel_outlets.h): their faces, DoFs, distal
    // pressures and the Jacobian's rank-one terms ---
    WindkesselOutlets<dim> outlets;
    /** The time levels of the step under way, as the outlets take them. */
    typename WindkesselOutlets<dim>::Clock
    clock() const
    {
      return {time, time_old, theta};
    }

    double                              time = 0, time_old = 0, theta = 1;
    /** Scales body forces and Dirichlet data (load continuation of steady solves). */
    double                              load_factor = 1.;
    /** Smallest cell area (volume) of the refined reference mesh [m^dim], over all processes,
     *  for the cell size stiffening. */
    double                              smallest_cell_measure = 1.;
    dealii::AffineConstraints<double>   zero_constraints;
    dealii::TrilinosWrappers::SparseMatrix trilinos_matrix;
    dealii::SparsityPattern                sparsity_pattern;
    dealii::SparseMatrix<double>           umfpack_matrix;
    dealii::SparseDirectUMFPACK            umfpack;
    // MUMPS or KLU through Amesos, kept across factorizations: the symbolic analysis
    // (ordering, elimination tree) depends on the sparsity pattern alone, so it is done
    // once per pattern and each new Jacobian pays only the numerical factorization.
    std::unique_ptr<Epetra_LinearProblem>  direct_problem;
    std::unique_ptr<Amesos_BaseSolver>     direct_solver;
    bool                                   have_factorization = false;
    bool                                   jacobian_is_current = false;
    // The predictor of the next step: the size [s] of the step that led from old_solution to
    // solution (0: no such step yet, or it failed), and whether cells converted since then.
    double                                 last_step_size        = 0.;
    bool                                   converted_since_step  = false;
    // The error control of adaptive steps (Time/Adaptive): its history and weights.
    StepErrorControl                       error_control;

    std::vector<std::pair<double, std::string>> pvd_records;

    /**
     * What the time loop carries from one step to the next beside the problem's own state
     * (solution, old_solution, cell_states, last_step_size, pvd_records) and the table's
     * rows (StepTable). A checkpoint is these: write_checkpoint() writes them,
     * read_checkpoint() reads them.
     */
    struct RunState
    {
      unsigned int      step = 0;                  // the last step done
      double            t    = 0;                  // [s] the time of the last step done
      double            largest_step_residual = 0; // the largest initial residual of a step
      std::vector<bool> written;                   // per output time: its snapshot is written
      double            t_good = 0;                // [s] the last converged state's time
      // Adaptive steps: the size of the next step [s] as the error control chose it, and
      // how many backward Euler steps are still to come after a conversion.
      double            next_step = 0;
      std::uint64_t     implicit_steps = 0;
      // Steps accepted at Time/Minimum time step above the tolerance (the first 3 said).
      unsigned int      floor_steps_above_tolerance = 0;
    };
    /** How one step of the table went: Newton's step cuts, and with adaptive steps its size
     *  [s], its error estimate (1: at the tolerance) and the sizes the control rejected. */
    struct StepRecord
    {
      unsigned int cuts     = 0;
      double       size     = 0;
      double       error    = 0;
      unsigned int rejected = 0;
    };

    // --- the per-step table (fsi_outputs.cc): its header and one row, units in the header ---
    std::string
    table_header() const;
    std::string
    table_row(double t, const NewtonInfo &info, const Functionals<dim> &f, double step_wall,
              const StepRecord &record) const;

    // --- checkpoints (fsi_checkpoint.cc) ---
    /** checkpoint.bin in the output directory, atomically; the Jacobian is then rebuilt,
     *  as after a restart, so that a restarted run takes exactly the uninterrupted steps. */
    void
    write_checkpoint(const RunState &state, const StepTable &table);
    /** The state and the table's rows after the step checkpoint.bin was written after;
     *  refuses other parameters. */
    void
    read_checkpoint(RunState &state, StepTable &table);
    /** Time/Initial state: another run's checkpoint, on this mesh or a coarser one of the
     *  same mesh file, with this time step or another. Returns its time [s]. */
    double
    read_initial_state(const std::string &file, RunState &state);

    // --- the time loop (fsi_run.cc) ---
    /** Where a transient run starts: t = 0, a checkpoint (restart) or another run's state
     *  (Time/Initial state). Writes the first row or snapshot; returns the first step. */
    unsigned int
    start_transient(RunState &state, StepTable &table);
    /** The step from t_begin to t_end [s], cut into smaller sub-steps where Newton fails, down
     *  to Time/Minimum time step; rupture before each sub-step. On failure the state is the
     *  last converged one, at state.t_good. */
    NewtonInfo
    advance(double t_begin, double t_end, RunState &state, unsigned int &cuts);
    /** One step of the error-controlled size from state.t (Time/Adaptive): rejected and
     *  retried smaller while its error estimate exceeds the tolerance, cut where Newton
     *  fails; it ends on the next output time, End time or conversion time when it reaches
     *  them. Sets state.t and state.next_step. On failure the state is the last converged
     *  one, at state.t_good. */
    NewtonInfo
    advance_adaptive(RunState &state, StepRecord &record);
    /** Where an adaptive step of size h [s] from t [s] ends: the next output time or End time
     *  when it would reach them (half way when it would stop just short), and the first
     *  time a failure-zone cell converts before that. */
    double
    adaptive_step_end(double t, double h, const RunState &state) const;
    /** The snapshot of an output time that t [s] is the nearest step to. */
    void
    write_due_snapshot(double t, unsigned int step, RunState &state);
    /** How near [s] a step's time must be to an output time to write its snapshot: half a
     *  fixed step, or round-off where adaptive steps land on the output times. */
    double
    snapshot_tolerance() const
    {
      return prm.time.adaptive ? 1e-9 * prm.time.end_time : 0.5 * prm.time.time_step + 1e-12;
    }

    // Body force expressions f_f, f_s [m/s^2]: [fluid, solid][at time, at time_old]; an
    // expression of neither the coordinates nor the time is evaluated once (set_time),
    // not at every quadrature point.
    std::unique_ptr<dealii::Function<dim>> body_force[2][2];
    bool                                   body_force_constant[2] = {false, false};
    dealii::Tensor<1, dim>                 body_force_value[2][2]; // m/s^2, when constant
    // Each cell's old level (old_level), by active cell index; written by the assembly
    // threads, each on its own cells.
    mutable std::vector<internal::OldLevel<dim>> old_levels;
    // The shape functions on every owned cell (setup): at the cell quadrature, at the det F
    // sample points and at the Gauss-Lobatto points of Mesh motion/Quadrature (if chosen).
    std::unique_ptr<internal::CellShapes<dim>> cell_shapes, det_F_shapes, motion_shapes;
  };

  /** The time [s] of the state a checkpoint.bin holds.
   * Throws std::runtime_error for a file that is not a checkpoint of this solver. */
  double
  checkpoint_time(const std::string &file);
} // namespace aortic
