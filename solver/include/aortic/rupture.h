// Rupture (cell conversion, Schussnig et al. 2019): solid cells of failure zones turn into fluid cells when a prescribed
// indicator phi(X, t) in reference coordinates X [m] and time t [s] is <= 0 at the cell
// centre. Conversion is monotone (a converted cell never turns back) and changes only a
// per-cell state that the assembly reads instead of the material id: the unknowns (v, u, p)
// live on the whole domain with a discontinuous pressure, so no DoF, constraint or sparsity
// pattern changes when a cell changes its equations.
#pragma once

#include <aortic/mesh.h>
#include <aortic/parameters.h>
#include <aortic/state_vector.h>

#include <deal.II/base/function_parser.h>
#include <deal.II/dofs/dof_handler.h>
#include <deal.II/fe/mapping.h>
#include <deal.II/grid/tria.h>
#include <deal.II/lac/vector.h>

#include <cstdint>
#include <functional>
#include <istream>
#include <limits>
#include <map>
#include <memory>
#include <ostream>
#include <string>
#include <vector>

namespace aortic
{
  /** What a cell obeys; the numbers are those of the snapshots' cell_state. */
  enum class CellState : unsigned char
  {
    fluid     = 0, // fluid from the start (material listed in Fluid/Material ids)
    solid     = 1, // solid (possibly in a failure zone, not failed yet)
    converted = 2  // was solid, failed: now fluid, for good
  };

  /** Per-step rupture quantities of the statistics table. */
  struct RuptureFunctionals
  {
    unsigned int converted_cells = 0;
    /** Measure of the converted cells [m^2 in 2D, m^3 in 3D], reference configuration. */
    double area_reference = 0;
    /** The same in the current configuration x = X + u: the integral of J = det F. */
    double area_current = 0;
    /** Smallest J over the quadrature points of the converted cells [1] (NaN: none). */
    double min_J_converted = std::numeric_limits<double>::quiet_NaN();
    /** The front: the largest reference coordinate [m] along the vessel's axis
     *  (Rupture/Vessel axis) of a converted cell's centre (NaN: none), where the tear
     *  reaches. */
    double front_position = std::numeric_limits<double>::quiet_NaN();
    /** The length along the vessel's axis [m] the converted cells cover: the measure of the
     *  union of their ranges along it (reference configuration), the torn length of a
     *  layer. */
    double converted_length = 0;
  };

  /**
   * The state of the active cells a process holds (its own and its ghosts; indexed by the
   * active cell index, which is this process's own numbering) and the failure zones that
   * change it. A cell's state is decided by the process that owns it and sent to the
   * processes that have the cell as a ghost. Copyable, so that a time step that fails can
   * restore the states it started from.
   */
  template <int dim>
  class CellStates
  {
  public:
    CellStates() = default;
    CellStates(const CellStates &other);
    CellStates &
    operator=(const CellStates &other);

    /** Parse the zones' indicators (already checked by the parameters) with the constants. */
    void
    set_zones(const parameters::Rupture &prm, const std::map<std::string, double> &constants);

    /** Every zone material must occur in the mesh: ParameterError naming the entry. */
    void
    check_against_mesh(const MeshCensus &census) const;

    /** States from the material ids (after refinement): fluid or solid, nothing converted.
     *  The states belong to @p tria from then on (its cells' owners and ghosts). */
    void
    initialize(const dealii::Triangulation<dim>                       &tria,
               const std::function<bool(dealii::types::material_id)> &is_fluid_material);

    /** Whether cells can fail: by an indicator (Failure zones) or a criterion (Failure
     *  criteria). Without either nothing about rupture is computed or written. */
    bool
    has_failure_zones() const
    {
      return !zones.empty() || has_criteria;
    }

    /** Convert the solid cells of @p cells (canonical_cell_index(), the same list on every
     *  process; failure computed from the solution) at time t [s]. Collective. Returns the
     *  active cell indices of this process's cells (own and ghosts) converted by this
     *  call, in increasing order. */
    std::vector<unsigned int>
    convert_cells(const std::vector<std::uint64_t> &cells, double t);

    /**
     * Convert every solid cell of a zone whose centre X_c satisfies phi(X_c, t) <= 0: each
     * process its own cells, then the ghosts from their owners. Collective. Returns the
     * active cell indices of this process's cells (own and ghosts) converted by this call
     * (in increasing order).
     */
    std::vector<unsigned int>
    convert(const dealii::Triangulation<dim> &tria, double t);

    /**
     * The earliest time in (t_begin, t_end] [s] at which a solid cell of a zone would
     * convert (phi(X_c, t) <= 0 there, phi > 0 at t_begin), to a bisection tolerance of
     * 1e-9 (t_end - t_begin); t_end when none would. Changes no state: an adaptive step ends
     * there, so that a cell converts at the time the front reaches its centre.
     */
    double
    first_conversion_time(const dealii::Triangulation<dim> &tria, double t_begin,
                          double t_end) const;

    bool
    is_fluid(const unsigned int active_cell_index) const
    {
      return states[active_cell_index] != CellState::solid;
    }
    CellState
    state(const unsigned int active_cell_index) const
    {
      return states[active_cell_index];
    }
    /** Damage d [1] of a cell (Rupture/Damage time): 0 intact, 1 failed. */
    double
    damage(const unsigned int active_cell_index) const
    {
      return damage_of[active_cell_index];
    }
    void
    set_damage(const unsigned int active_cell_index, const double d)
    {
      damage_of[active_cell_index] = d;
    }
    /** Time of conversion [s], -1 for a cell that never converted. */
    double
    conversion_time(const unsigned int active_cell_index) const
    {
      return converted_at[active_cell_index];
    }
    /** Converted cells over all processes. */
    unsigned int
    n_converted() const
    {
      return n_converted_cells;
    }
    std::size_t
    size() const
    {
      return states.size();
    }

    /** The states, conversion times and damage of all cells in canonical order (binary, for
     *  checkpoints; not the zones), gathered from their owners: collective, the first
     *  process writes them to @p out, the others nothing. */
    void
    save(std::ostream &out) const;
    /** Read what save() wrote, for the same mesh (each process its own cells and ghosts);
     *  std::runtime_error if it does not fit. */
    void
    load(std::istream &in);

  private:
    /** phi at a cell's centre X_c [m] and time t [s]: the smallest over the zones of the
     *  cell's material, +infinity where none has it. */
    double
    indicator(const typename dealii::Triangulation<dim>::active_cell_iterator &cell,
              const dealii::Point<dim> &centre, double t) const;
    /** The ghosts' states from their owners; returns the ghosts converted since. */
    std::vector<unsigned int>
    update_ghosts();

    struct Zone
    {
      std::vector<dealii::types::material_id>     material_ids;
      std::string                                 expression;
      std::unique_ptr<dealii::FunctionParser<dim>> phi;
    };
    std::vector<Zone>                  zones;
    std::map<std::string, double>      constants;
    bool                               has_criteria = false;
    std::vector<CellState>             states;
    std::vector<double>                converted_at;
    std::vector<double>                damage_of; // [1], per active cell
    unsigned int                       n_converted_cells = 0; // over all processes
    const dealii::Triangulation<dim>  *tria              = nullptr;
  };

  /**
   * The failure criteria (Rupture/Failure criteria) on a mesh: which cells each covers, the
   * nonlocal weights, and at a state the failure measure of every cell a process owns and
   * its failure index measure / strength [1]. The measure is computed from the solution at the end of a step:
   * the Cauchy stress sigma = J^-1 F S F^T of the St. Venant-Kirchhoff law (the solid's
   * own stress, not the foundation's) at the Gauss points, reduced per cell (mean or
   * maximum), then averaged over the nonlocal length.
   */
  template <int dim>
  class FailureCriteria
  {
  public:
    /** The measure [Pa or J/m^3] and index [1] per active cell of this process, set on the
     *  cells it owns; 0 elsewhere, outside the criteria and in cells that are not solid. */
    struct Field
    {
      std::vector<double> measure, index;
    };

    void
    set(const parameters::Rupture &prm)
    {
      rupture = prm;
    }
    bool
    empty() const
    {
      return rupture.criteria.empty();
    }
    /** Every criterion's material must occur in the mesh: ParameterError naming the entry. */
    void
    check_against_mesh(const MeshCensus &census) const;
    /** Each cell's criterion and the nonlocal neighbours, for the final (refined) mesh: those
     *  of a process's own cells, which other processes' cells within the nonlocal length
     *  are among (collective). */
    void
    initialize(const dealii::Triangulation<dim> &tria);
    /** The measure and index of this process's cells at @p state (collective). */
    Field
    evaluate(const dealii::Mapping<dim> &mapping, const dealii::DoFHandler<dim> &dof_handler,
             const CellStates<dim> &cell_states, const parameters::Solid &solid,
             const StateVector &state) const;
    /** The damage of a step of size h [s] at @p field (Rupture/Damage time > 0): d += h
     *  (index - 1) / tau where the index exceeds 1, at most 1. */
    void
    accumulate_damage(CellStates<dim> &cell_states, const Field &field, double h) const;
    /**
     * The cells that fail at @p field: intact solid cells of a criterion with index >= 1
     * (with a damage time: with damage 1)
     * that share a face with a cell fluid now (lumen, tear, converted), so that the front
     * moves at most one cell per evaluation and never jumps over intact cells. Their
     * canonical_cell_index(), from all processes (collective, the same list on each),
     * largest index first (ties by canonical index).
     */
    std::vector<std::uint64_t>
    failing(const dealii::Triangulation<dim> &tria, const CellStates<dim> &cell_states,
            const Field &field) const;
    /** Whether an intact cell of a criterion shares a face with a cell fluid now: where the
     *  tear may grow. */
    bool
    at_front(const typename dealii::Triangulation<dim>::active_cell_iterator &cell,
             const CellStates<dim>                                          &cell_states) const;
    /** At the front (at_front()): the largest failure index [1] and the largest damage [1]
     *  (0: no such cell) over all processes (collective), how near the tear is to growing. */
    std::pair<double, double>
    front_state(const dealii::Triangulation<dim> &tria, const CellStates<dim> &cell_states,
                const Field &field) const;

  private:
    parameters::Rupture rupture;
    std::vector<int>    criterion_of; // per active cell: its criterion, -1 none
    /** Per own active cell of a criterion with a nonlocal length: (slot, w(r) |K|) of the
     *  cells of its criterion within the length, itself included, in canonical order. A
     *  slot below the number of active cells is one of this process's own cells, above it
     *  (minus that number) a cell of another process, received in evaluate(). */
    std::vector<std::vector<std::pair<unsigned int, double>>> neighbours;
    /** Per other process: this process's own cells (active cell index) whose measure it
     *  needs, and where in the received slots those of that process go. */
    std::map<unsigned int, std::vector<unsigned int>> sent_to;
    std::map<unsigned int, unsigned int>              first_slot_from;
    unsigned int                                      n_received = 0;
  };

  /**
   * Start values of the pressure unknowns of freshly converted cells in @p state (FE system
   * (v, u, p) with p the component 2 dim, discontinuous): the face-weighted mean pressure of
   * the cell's fluid neighbours, propagated through the freshly converted cells; a cell that
   * no fluid region reaches (a closed false lumen) takes the mean normal stress of its solid
   * state, -tr(sigma_s)/dim, which is the pressure the surrounding wall was carrying there.
   * The pressure is set to that constant on the cell by an L2 projection. v and u are kept.
   */
  template <int dim>
  void
  initialize_converted_pressure(const dealii::Mapping<dim>       &mapping,
                                const dealii::DoFHandler<dim>    &dof_handler,
                                const CellStates<dim>            &cell_states,
                                const std::vector<unsigned int>  &converted,
                                const parameters::Solid          &solid,
                                StateVector           &state);

  /** Converted cells, their measure (reference and current), their smallest J, and how far
   *  they reach along the coordinate axis (0: x, 1: y, 2: z) of the vessel. */
  template <int dim>
  RuptureFunctionals
  compute_rupture_functionals(const dealii::Mapping<dim>    &mapping,
                              const dealii::DoFHandler<dim> &dof_handler,
                              const CellStates<dim>         &cell_states,
                              const StateVector  &state,
                              unsigned int                   vessel_axis = 0);
} // namespace aortic
