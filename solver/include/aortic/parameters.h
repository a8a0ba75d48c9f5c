// Run-time parameters of the FSI solver: one struct per subsection of the parameter file,
// each with declare_parameters / parse_parameters (deal.II tutorial style, step-44). Each
// subsection's entries are one table in source/ (name, member, default, pattern,
// documentation; source/parameter_table.h) from which both functions work. Every entry
// documents its unit; parse_parameters rejects physically meaningless values with a
// message naming the entry, so a bad file stops before any expensive work.
//
// A member named *_text holds an entry's text as the file gives it (after the mesh's
// sidecar filled it in, for Mesh); parse_parameters converts it into the member that the
// rest of the solver uses.
#pragma once

#include <deal.II/base/parameter_handler.h>
#include <deal.II/base/point.h>
#include <deal.II/base/types.h>
#include <deal.II/grid/tria.h>

#include <map>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

namespace aortic
{
  /** A bad parameter: the message names the subsection and entry. */
  class ParameterError : public std::runtime_error
  {
  public:
    ParameterError(const std::string &entry, const std::string &what);
  };

  /**
   * A vector-valued Dirichlet datum on one boundary: one muparser expression per component,
   * each a function of x, y, (z,) t and of the user constants.
   */
  struct BoundaryExpression
  {
    dealii::types::boundary_id boundary_id;
    std::vector<std::string>   components;
  };

  namespace parameters
  {
    struct Mesh
    {
      std::string  file;
      unsigned int global_refinements;
      /** Boundary ids whose faces (and the cells behind them) follow a circle/sphere. */
      std::vector<dealii::types::boundary_id> spherical_manifold_boundaries;
      std::vector<double>                     spherical_manifold_center;
      /** A cylinder about the axis through point in direction axis (3D; empty: none): the
       *  cells with every vertex at least radius [m] from the axis, and the faces at radius,
       *  follow cylinders about it (a layered tube's wall and the lumen's surface). */
      std::vector<double> cylindrical_manifold_axis, cylindrical_manifold_point;
      double              cylindrical_manifold_radius = 0.;
      /** A curved tube (3 coordinates [m]; empty: straight): its axis an arc about this
       *  centre, starting at point along axis (aortic/mesh.h, BentTubeManifold). */
      std::vector<double> cylindrical_manifold_bend_center;
      std::string spherical_manifold_boundaries_text, spherical_manifold_center_text;
      std::string cylindrical_manifold_axis_text, cylindrical_manifold_point_text;
      std::string cylindrical_manifold_bend_center_text;
      /** The circle of the mesh's sidecar (meshing/'s .json beside the .msh), if it records
       *  one: fills the two members above (the parameter file left them empty) and returns
       *  the boundaries' names, comma-separated; "" without one. */
      std::string read_sidecar_manifold();
      /** The cylinder of the sidecar, when the parameter file names none. */
      void read_sidecar_cylinder();
      /** The tube's manifolds on @p tria from the cylinder's entries (aortic/mesh.h,
       *  attach_tube_manifolds), which are checked first: a ParameterError naming the entry
       *  for a zero axis, a bend centre off the plane normal to the axis or nearer than the
       *  radius, or a radius with no cell outside it. */
      void attach_tube_manifolds(dealii::Triangulation<3> &tria) const;

      static void declare_parameters(dealii::ParameterHandler &prm);
      void        parse_parameters(dealii::ParameterHandler &prm);
    };

    struct FiniteElements
    {
      /** k of Q_k (velocity, displacement) / P_{k-1} discontinuous (pressure). */
      unsigned int degree;
      /** Degree of the MappingQ; 0 means "the velocity degree". */
      unsigned int mapping_degree;

      static void declare_parameters(dealii::ParameterHandler &prm);
      void        parse_parameters(dealii::ParameterHandler &prm);
    };

    struct Fluid
    {
      double                                  density;             // kg/m^3
      double                                  kinematic_viscosity; // m^2/s
      std::vector<dealii::types::material_id> material_ids;
      std::vector<std::string>                body_force; // m/s^2, expressions of x,y,(z),t
      /** Streamline-upwind Petrov-Galerkin stabilisation of the momentum equation (Fluid/
       *  Convection stabilization = SUPG): for cell Reynolds numbers |v - w| h / nu >> 1,
       *  where the Galerkin form oscillates from node to node. */
      bool                                    supg = false;
      std::string material_ids_text, body_force_text;
      std::string convection_stabilization_text; // none|SUPG

      static void declare_parameters(dealii::ParameterHandler &prm);
      void        parse_parameters(dealii::ParameterHandler &prm);
    };

    struct Solid
    {
      double                                  density;         // kg/m^3
      double                                  youngs_modulus;  // Pa
      double                                  poisson_ratio;   // 1
      std::vector<dealii::types::material_id> material_ids;
      /** Solid materials held rigid and fixed (v = u = 0 on all their DoFs), e.g. the bar of
       * the CFD benchmarks. */
      std::vector<dealii::types::material_id> rigid_material_ids;
      std::vector<std::string>                body_force; // m/s^2
      /** A spring and dashpot per volume of every solid cell, -kappa u - eta du/dt: in 2D
       *  the hoop stiffness a section of a tube lacks, kappa ~ E / r^2, and the wall's
       *  viscous damping. */
      double foundation_stiffness = 0.; // kappa [Pa/m^2]
      double foundation_damping   = 0.; // eta [Pa s/m^2]
      /** E [Pa] of the solid materials that differ from youngs_modulus (a flap softer or
       *  stiffer than the wall it is torn from). */
      std::map<dealii::types::material_id, double> youngs_modulus_by_material;
      std::string material_ids_text, rigid_material_ids_text, body_force_text;
      std::string youngs_modulus_by_material_text;

      /** Young's modulus [Pa] of cells of material @p m: its own, or youngs_modulus. */
      double youngs_modulus_of(dealii::types::material_id m) const;
      /** Lamé parameters derived from E and nu (Pa): of youngs_modulus, or of the cells of
       *  material @p m. */
      double mu() const;
      double lambda() const;
      double mu(dealii::types::material_id m) const;
      double lambda(dealii::types::material_id m) const;

      static void declare_parameters(dealii::ParameterHandler &prm);
      void        parse_parameters(dealii::ParameterHandler &prm);
    };

    /** Cells left out of the problem (e.g. the fluid of the CSM benchmarks). */
    struct Inactive
    {
      std::vector<dealii::types::material_id> material_ids;
      std::string                             material_ids_text;

      static void declare_parameters(dealii::ParameterHandler &prm);
      void        parse_parameters(dealii::ParameterHandler &prm);
    };

    struct MeshMotion
    {
      double alpha_u; // 1 (scales the artificial harmonic extension)
      bool   jacobian_stiffening; // the J^-1 factor of the mesh-motion equation (true) or plain harmonic (false)
      double      cell_size_stiffening; // 1, exponent chi of (|K_min| / |K|)^chi (0: off)
      bool        lobatto_quadrature;   // the mesh-motion term at Gauss-Lobatto (true) or Gauss points
      std::string quadrature_text;      // Gauss|Gauss-Lobatto

      static void declare_parameters(dealii::ParameterHandler &prm);
      void        parse_parameters(dealii::ParameterHandler &prm);
    };

    struct BoundaryConditions
    {
      /** Named constants usable in all expressions, e.g. "U=0.2, H=0.41". */
      std::map<std::string, double>   constants;
      std::vector<BoundaryExpression> velocity;     // m/s
      std::vector<BoundaryExpression> displacement; // m
      std::vector<dealii::types::boundary_id> do_nothing;
      /** The backflow term -beta rho_f / 2 (v.n)_- v on the do-nothing boundaries [1]; 0: off. */
      double backflow_beta = 0.;
      /** Spring-dashpot support of a solid boundary, the tissue around a vessel. */
      struct RobinSupport
      {
        dealii::types::boundary_id boundary_id;
        double                     stiffness; // Pa/m, k_s: traction per displacement
        double                     damping;   // Pa s/m, c_s: traction per velocity
      };
      std::vector<RobinSupport> robin_support;
      /**
       * A three-element Windkessel (RCR) outlet: p_out = P_c + R_p Q on a do-nothing boundary,
       * C dP_c/dt = Q - (P_c - P_ref) / R_d, with Q the volume flux out through it. In 2D
       * Q is per unit depth [m^2/s], so R is in Pa s/m^2 and C in m^2/Pa; in 3D Q [m^3/s],
       * R [Pa s/m^3], C [m^3/Pa].
       */
      struct Windkessel
      {
        dealii::types::boundary_id boundary_id;
        double proximal_resistance; // R_p [Pa s/m^2 (2D), Pa s/m^3 (3D)], >= 0
        double compliance;          // C [m^2/Pa (2D), m^3/Pa (3D)], > 0
        double distal_resistance;   // R_d, as R_p, > 0
        double reference_pressure;  // P_ref [Pa], the pressure the distal bed drains to
        double initial_pressure;    // P_c at t = 0 [Pa]
      };
      std::vector<Windkessel> windkessel;
      /** The outlets' pressures rise smoothly, times (1 - cos(pi t / T)) / 2, over their first
       *  T [s] (0: at once): a start-up that loads the walls gently with P_0. */
      double windkessel_ramp_time = 0.;
      std::string constants_text, velocity_text, displacement_text, do_nothing_text;
      std::string robin_support_text, windkessel_text;

      static void declare_parameters(dealii::ParameterHandler &prm);
      void        parse_parameters(dealii::ParameterHandler &prm, unsigned int dim);
    };

    struct Time
    {
      bool        steady;
      double      end_time;  // s
      double      time_step; // s
      std::string scheme;    // "shifted Crank-Nicolson", "Crank-Nicolson", "backward Euler", "theta"
      double      theta;     // 1, only for scheme = theta
      // --- rupture branch: time-step cuts on Newton failure ---
      double      step_cut_factor;   // 1, in (0, 1): a failed step is retried with dt * factor
      double      minimum_time_step; // s, the floor below which the run stops
      // --- end rupture branch ---
      // --- error-controlled step size (Adaptive = true); Time step is then the first step ---
      bool   adaptive;
      double velocity_tolerance;     // m/s, the local error allowed per step in any velocity DoF
      double displacement_tolerance; // m, the same for any displacement DoF
      double maximum_time_step;      // s
      double safety_factor;          // 1, in (0, 1)
      double maximum_step_growth;    // 1, > 1
      std::string initial_state; // path of another run's checkpoint to start from; "": at rest, t = 0

      /** The implicitness theta of the one-step scheme for time step dt. */
      double theta_for(double dt) const;
      /** The steps of a transient run: ceil(End time / Time step), the last ending on or just
       *  after End time. */
      unsigned int n_steps() const;

      static void declare_parameters(dealii::ParameterHandler &prm);
      void        parse_parameters(dealii::ParameterHandler &prm);
    };

    struct Newton
    {
      unsigned int max_iterations;
      double       absolute_tolerance; // residual l2 norm, in the units of the residual
      double       relative_tolerance; // 1
      double       update_tolerance;   // 1
      double       round_off_floor;    // 1, of the initial residual
      unsigned int max_line_search_steps;
      bool         natural_monotonicity; // line search: also accept by |J^-1 R| (Deuflhard)
      bool         reuse_jacobian;
      double       reuse_contraction; // 1
      double       divergence_limit;  // 1

      static void declare_parameters(dealii::ParameterHandler &prm);
      void        parse_parameters(dealii::ParameterHandler &prm);
    };

    struct LinearSolver
    {
      std::string solver; // MUMPS, UMFPACK, KLU (direct), FGMRES (iterative)
      double       tolerance;      // FGMRES: |b - A x| <= this |b| [1]
      unsigned int max_iterations; // FGMRES: iterations per linear solve [1]
      unsigned int restart_length; // FGMRES: Krylov vectors before a restart [1]
      std::string  block_solves;   // FGMRES: each block's inverse, AMG (V-cycle) or MUMPS
      std::string  pressure_schur; // FGMRES: the pressure Schur complement, SIMPLE or LSC
      unsigned int pressure_cycles; // FGMRES: AMG V-cycles per application of its inverse
      std::string  pressure_coarse_space; // FGMRES: none, or Q1 (L^-1's continuous correction)
      double       inner_tolerance;  // FGMRES: inner GMRES on the AMG blocks to this |r|/|b| (0: none) [1]
      unsigned int inner_iterations; // FGMRES: inner GMRES iterations at most [1]
      bool        reuse_analysis; // keep MUMPS's / KLU's symbolic analysis across Jacobians
      unsigned int blas_threads;  // OpenBLAS threads in the factorization (0: as the environment says)
      bool iterative_refinement; // direct solvers: refine a solve with a fresh Jacobian

      static void declare_parameters(dealii::ParameterHandler &prm);
      void        parse_parameters(dealii::ParameterHandler &prm);
    };

    struct Output
    {
      std::string                      directory;
      std::vector<double>              output_times; // s
      bool                             write_snapshots;
      std::vector<std::vector<double>> probe_points; // m
      std::vector<dealii::types::boundary_id> force_boundaries;
      std::vector<dealii::types::material_id> force_materials;
      unsigned int                            threads;
      bool                                    verbose;
      double progress_interval; // s of wall time between progress lines (0: every step)
      unsigned int                            checkpoint_interval; // steps, 0: none
      bool energy_balance; // the energy terms in the per-step table
      std::string output_times_text, probe_points_text, force_boundaries_text, force_materials_text;

      static void declare_parameters(dealii::ParameterHandler &prm);
      void        parse_parameters(dealii::ParameterHandler &prm, unsigned int dim);
    };

    // --- rupture branch: failure zones; parsed in source/rupture.cc ---
    /** One failure zone: solid materials and an indicator phi(x, y, (z,) t) [m, s]. */
    struct FailureZone
    {
      std::vector<dealii::types::material_id> material_ids;
      std::string                             indicator; // muparser, <= 0 means failed
    };

    /** A failure criterion: the intact solid cells of its materials fail where a measure of
     *  the computed solution reaches the strength (Rupture/Failure criteria). */
    struct FailureCriterion
    {
      enum class Measure
      {
        max_principal_stress, // the largest eigenvalue of the Cauchy stress [Pa]
        strain_energy_density // the St. Venant-Kirchhoff W(E) per reference volume [J/m^3]
      };
      std::vector<dealii::types::material_id> material_ids;
      Measure                                 measure  = Measure::max_principal_stress;
      double                                  strength = 0; // Pa or J/m^3, positive
    };

    struct Rupture
    {
      std::vector<FailureZone> zones; // empty: no rupture, nothing is paid for it
      std::vector<FailureCriterion> criteria; // empty: failure by the indicators alone
      /** How a cell's measure is taken from its quadrature points: the mean over the cell
       *  (reference volume) or their largest value. */
      bool quadrature_maximum = false;
      /** l [m]: the measure of a cell is the mean of the cell measures of its criterion's
       *  intact cells whose centres lie within l, weighted by (1 - r^2/l^2)^2 |K|; 0: local. */
      double nonlocal_length = 0.;
      /** At most this many cells fail by the criteria in one step; when more would, the
       *  step is repeated smaller [1]. */
      unsigned int max_conversions_per_step = 4;
      /** tau [s]: a cell's damage d grows at the rate (index - 1)/tau while its failure index
       *  exceeds 1 and never heals; the cell fails at d = 1. 0: it fails when the index
       *  reaches 1. */
      double damage_time = 0.;
      /** The coordinate axis the vessel runs along (0: x, 1: y, 2: z): where the front and
       *  the torn length are measured. */
      unsigned int vessel_axis = 0;
      std::string  failure_zones_text, failure_criteria_text;
      std::string  failure_measure_text; // cell mean|quadrature maximum
      std::string  vessel_axis_text;     // x|y|z

      static void declare_parameters(dealii::ParameterHandler &prm);
      /** Needs the constants of the expressions and the solid materials (zones must be
       * deformable solid). */
      void parse_parameters(dealii::ParameterHandler &prm, unsigned int dim,
                            const std::map<std::string, double> &constants, const Solid &solid,
                            const Fluid &fluid, bool steady);

    private:
      void parse_criteria(const std::string &value, const Solid &solid, const Fluid &fluid);
    };
    // --- end rupture branch ---

    /** All subsections together. */
    struct All
    {
      Mesh               mesh;
      FiniteElements     fe;
      Fluid              fluid;
      Solid              solid;
      Inactive           inactive;
      MeshMotion         mesh_motion;
      BoundaryConditions bc;
      Time               time;
      Newton             newton;
      LinearSolver       linear_solver;
      Output             output;
      Rupture            rupture; // rupture branch

      static void declare_parameters(dealii::ParameterHandler &prm);
      void        parse_parameters(dealii::ParameterHandler &prm, unsigned int dim);
    };
  } // namespace parameters

  /**
   * Declare everything, read @p file (.prm or .json; unknown entries and entries that do
   * not match their pattern throw a ParameterError naming them), and parse it.
   * @p overrides are "Subsection/Entry=value" strings applied after reading the file (the
   * command line's --set), checked like the file's entries.
   */
  parameters::All
  read_parameters(const std::string &file, unsigned int dim, dealii::ParameterHandler &prm,
                  const std::vector<std::string> &overrides = {});

  /**
   * Only Mesh/File of @p file with @p overrides (checked as above, but nothing is parsed
   * for a dimension): the mesh tells the dimension the whole file is then parsed for.
   */
  std::string
  read_mesh_file_entry(const std::string &file, const std::vector<std::string> &overrides = {});

  /**
   * The parameters that shape the solution, one "Subsection/Entry = value" per line, which a
   * checkpoint must match to be continued from: all but Time/End time (a restart may go
   * further), Output (what is written, not what is computed), and Newton and Linear solver
   * (how each step's equations are solved, not which; so a run that stopped because Newton
   * failed can continue with other Newton settings).
   */
  std::string
  restart_fingerprint(const dealii::ParameterHandler &prm);

  /** The same from a string in .prm syntax (used by the tests). */
  parameters::All
  read_parameters_from_string(const std::string &text, unsigned int dim,
                              dealii::ParameterHandler &prm);

  /** Boundary id from a tag name of meshing/tags.json or a plain integer. */
  dealii::types::boundary_id
  parse_boundary(const std::string &name_or_id, const std::string &entry);
  dealii::types::material_id
  parse_material(const std::string &name_or_id, const std::string &entry);

  /** Split @p s at @p sep where not inside parentheses, trimming blanks. */
  std::vector<std::string>
  split_top_level(const std::string &s, char sep);
} // namespace aortic
