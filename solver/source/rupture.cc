// Rupture: failure zones in the parameter file, the per-cell state, conversion of failed
// solid cells to fluid, the start pressure of converted cells, and the rupture functionals.
#include <aortic/constitutive.h>
#include <aortic/kinematics.h>
#include <aortic/rupture.h>
#include <aortic/tags.h>

#include "parameter_table.h"

#include <deal.II/base/bounding_box.h>
#include <deal.II/base/exceptions.h>
#include <deal.II/base/mpi.h>
#include <deal.II/base/quadrature_lib.h>
#include <deal.II/base/symmetric_tensor.h>
#include <deal.II/base/utilities.h>
#include <deal.II/fe/fe_values.h>
#include <deal.II/grid/grid_tools.h>
#include <deal.II/lac/full_matrix.h>
#include <deal.II/numerics/rtree.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <map>
#include <sstream>
#include <stdexcept>
#include <tuple>

namespace aortic
{
  using namespace dealii;

  namespace
  {
    const char *const zones_entry    = "Rupture/Failure zones";
    const char *const criteria_entry = "Rupture/Failure criteria";

    std::string
    prm_double_text(const double x)
    {
      std::ostringstream s;
      s << x;
      return s.str();
    }

    /** Every one of @p materials has cells in the mesh, or a ParameterError for @p entry. */
    void
    require_in_mesh(const std::vector<types::material_id> &materials, const MeshCensus &census,
                    const char *entry)
    {
      for (const auto m : materials)
        if (census.cells_per_material.count(m) == 0)
          throw ParameterError(entry, "material " + material_name(m) + " (id " +
                                        std::to_string(m) + ") does not occur in the mesh");
    }

    /** A material that may fail: a deformable solid, neither fluid nor rigid. */
    void
    require_failing_solid(const types::material_id m, const parameters::Solid &solid,
                          const parameters::Fluid &fluid, const char *entry)
    {
      const auto has = [m](const std::vector<types::material_id> &list) {
        return std::find(list.begin(), list.end(), m) != list.end();
      };
      const std::string name = "material " + material_name(m) + " (id " + std::to_string(m) + ")";
      if (has(fluid.material_ids))
        throw ParameterError(entry, name + " is fluid already");
      if (!has(solid.material_ids))
        throw ParameterError(entry, name + " is not in Solid/Material ids");
      if (has(solid.rigid_material_ids))
        throw ParameterError(entry, name + " is rigid (Solid/Rigid material ids) and cannot fail");
    }

    std::string
    variables(const unsigned int dim)
    {
      return dim == 2 ? "x,y,t" : "x,y,z,t";
    }

    // deal.II's exception text without file, line and stack trace.
    std::string
    exception_text(const ExceptionBase &e)
    {
      std::ostringstream s;
      e.print_info(s);
      std::string out;
      bool        blank = false;
      for (const char c : s.str())
        {
          const bool space = std::isspace(static_cast<unsigned char>(c));
          if (!(space && blank))
            out += space ? ' ' : c;
          blank = space;
        }
      return Utilities::trim(out);
    }

    // Parse (and evaluate once, muparser reports unknown names only then) an indicator.
    template <int dim>
    std::unique_ptr<FunctionParser<dim>>
    make_indicator(const std::string &expression, const std::map<std::string, double> &constants)
    {
      auto f = std::make_unique<FunctionParser<dim>>(1);
      f->initialize(variables(dim), expression, constants, true);
      Point<dim> p;
      for (unsigned int d = 0; d < dim; ++d)
        p[d] = 0.1;
      f->set_time(0.1);
      (void)f->value(p);
      return f;
    }
  } // namespace

  namespace parameters
  {
    using internal::Subsection;

    namespace
    {
      const Subsection<Rupture> &
      rupture_entries()
      {
        static const Subsection<Rupture> entries(
          "Rupture",
          {
            {"Failure zones", &Rupture::failure_zones_text, "", Patterns::Anything(),
             "Failure zones: 'materials: phi; materials: phi; ...', materials a "
             "comma-separated list of solid material names/ids (meshing/tags.json), phi a muparser "
             "expression of the reference coordinates x, y, (z) [m], the time t [s] and the "
             "constants of Boundary conditions/Constants. In each time step (and at t = 0) every "
             "solid cell of a zone whose centre has phi <= 0 becomes fluid for good. The paper: "
             "'rupturable_layer: x - 0.025 - 0.0045*t'. Empty: no rupture."},
            {"Failure criteria", &Rupture::failure_criteria_text, "", Patterns::Anything(),
             "Failure computed from the solution: 'materials: criterion, strength; ...', "
             "criterion max_principal_stress (the largest eigenvalue of the in-plane Cauchy "
             "stress, strength [Pa]) or strain_energy_density (the St. Venant-Kirchhoff energy "
             "per reference volume, strength [J/m^3]). At the end of every step each intact solid "
             "cell of the materials that shares a face with a fluid cell (lumen, tear or "
             "converted) and whose measure (Failure measure, Nonlocal length) is at least the "
             "strength becomes fluid for good, so that the tear grows from where it is. A "
             "material may also be in Failure zones: it fails by whichever comes first. Transient "
             "runs only. Empty: none."},
            {"Failure measure", &Rupture::failure_measure_text,
             "cell mean", Patterns::Selection("cell mean|quadrature maximum"),
             "The measure of a cell from its Gauss points: their mean over the cell "
             "(reference volume) or their largest value."},
            {"Nonlocal length", &Rupture::nonlocal_length, "0", Patterns::Double(),
             "l [m], >= 0: a cell's measure is the weighted mean of the measures of "
             "the intact cells of its criterion whose centres lie within l "
             "(reference coordinates, weight (1 - r^2/l^2)^2 times the cell's "
             "volume), so that the failure measure does not sharpen with the mesh; "
             "0: each cell its own."},
            {"Damage time", &Rupture::damage_time, "0", Patterns::Double(),
             "tau [s], >= 0: rate-limited failure. A cell's damage d in [0, 1] "
             "grows by dt (index - 1) / tau in every step in which its failure "
             "index (measure / strength) exceeds 1, never decreases, and the cell "
             "fails at d = 1 (a cell at index 2 fails after tau). The wall keeps its "
             "stiffness until then. 0: a cell fails in the step its index reaches "
             "1."},
            {"Vessel axis", &Rupture::vessel_axis_text, "x", Patterns::Selection("x|y|z"),
             "The coordinate axis the vessel runs along (x in the channel, z in "
             "the tube): the table's front_position [m] and converted_length [m] "
             "are measured along it."},
            {"Maximum conversions per step", &Rupture::max_conversions_per_step,
             "4", Patterns::Integer(1),
             "At most this many cells fail by the criteria in one step [1]; when "
             "more would, the step is repeated with Time/Step cut factor times its "
             "size, so that the event is resolved in time. At Time/Minimum time "
             "step the cells with the largest measure fail and the rest wait a step."},
          });
        return entries;
      }
    } // namespace

    void
    Rupture::declare_parameters(ParameterHandler &prm)
    {
      rupture_entries().declare(prm);
    }

    void
    Rupture::parse_parameters(ParameterHandler &prm, const unsigned int dim,
                              const std::map<std::string, double> &constants, const Solid &solid,
                              const Fluid &fluid, const bool steady)
    {
      rupture_entries().read(prm, *this);
      quadrature_maximum = failure_measure_text == "quadrature maximum";
      vessel_axis        = static_cast<unsigned int>(vessel_axis_text[0] - 'x'); // x|y|z
      if (vessel_axis >= dim)
        throw ParameterError("Rupture/Vessel axis",
                             "is z, but the mesh is " + std::to_string(dim) + "D");
      if (!(damage_time >= 0.) || !std::isfinite(damage_time))
        throw ParameterError("Rupture/Damage time", "must be >= 0 s (0: no damage), not " +
                                                      prm_double_text(damage_time));
      if (!(nonlocal_length >= 0.) || !std::isfinite(nonlocal_length))
        throw ParameterError("Rupture/Nonlocal length", "must be >= 0 m (0: local), not " +
                                                          prm_double_text(nonlocal_length));
      parse_criteria(failure_criteria_text, solid, fluid);
      if (!criteria.empty() && steady)
        throw ParameterError(criteria_entry, "failure computed from the solution needs a "
                                             "transient run (Time/Steady = false)");
      zones.clear();
      for (const auto &item : split_top_level(failure_zones_text, ';'))
        {
          // The first colon separates the materials from phi (phi may hold "?:" itself).
          const auto colon = item.find(':');
          if (colon == std::string::npos)
            throw ParameterError(zones_entry,
                                 "item '" + item + "' is not of the form 'materials: phi'");
          FailureZone zone;
          for (const auto &m : split_top_level(item.substr(0, colon), ','))
            zone.material_ids.push_back(parse_material(m, zones_entry));
          zone.indicator = Utilities::trim(item.substr(colon + 1));
          if (zone.material_ids.empty())
            throw ParameterError(zones_entry, "item '" + item + "' names no material");
          if (zone.indicator.empty())
            throw ParameterError(zones_entry, "item '" + item + "' has no indicator phi");
          for (const auto m : zone.material_ids)
            require_failing_solid(m, solid, fluid, zones_entry);
          try
            {
              if (dim == 2)
                make_indicator<2>(zone.indicator, constants);
              else
                make_indicator<3>(zone.indicator, constants);
            }
          catch (const ExceptionBase &e)
            {
              throw ParameterError(zones_entry, "indicator '" + zone.indicator +
                                                  "' does not parse: " + exception_text(e));
            }
          catch (const std::exception &e)
            {
              throw ParameterError(zones_entry, "indicator '" + zone.indicator +
                                                  "' does not parse: " + e.what());
            }
          zones.push_back(zone);
        }
    }

    void
    Rupture::parse_criteria(const std::string &value, const Solid &solid, const Fluid &fluid)
    {
      criteria.clear();
      std::vector<types::material_id> seen;
      for (const auto &item : split_top_level(value, ';'))
        {
          const auto colon = item.find(':');
          const std::vector<std::string> fields =
            colon == std::string::npos ? std::vector<std::string>() :
                                         split_top_level(item.substr(colon + 1), ',');
          if (fields.size() != 2)
            throw ParameterError(criteria_entry, "item '" + item +
                                                   "' is not of the form 'materials: "
                                                   "criterion, strength'");
          FailureCriterion criterion;
          for (const auto &m : split_top_level(item.substr(0, colon), ','))
            criterion.material_ids.push_back(parse_material(m, criteria_entry));
          if (criterion.material_ids.empty())
            throw ParameterError(criteria_entry, "item '" + item + "' names no material");
          for (const auto m : criterion.material_ids)
            {
              require_failing_solid(m, solid, fluid, criteria_entry);
              if (std::find(seen.begin(), seen.end(), m) != seen.end())
                throw ParameterError(criteria_entry, "material " + material_name(m) +
                                                       " has more than one criterion");
              seen.push_back(m);
            }
          const std::string name = Utilities::trim(fields[0]);
          if (name == "max_principal_stress")
            criterion.measure = FailureCriterion::Measure::max_principal_stress;
          else if (name == "strain_energy_density")
            criterion.measure = FailureCriterion::Measure::strain_energy_density;
          else
            throw ParameterError(criteria_entry, "unknown criterion '" + name +
                                                   "' (known: max_principal_stress [Pa], "
                                                   "strain_energy_density [J/m^3])");
          const std::string strength = Utilities::trim(fields[1]);
          char             *end      = nullptr;
          criterion.strength         = std::strtod(strength.c_str(), &end);
          if (strength.empty() || *end != '\0' || !std::isfinite(criterion.strength))
            throw ParameterError(criteria_entry, "strength '" + strength + "' is not a number");
          if (!(criterion.strength > 0.))
            throw ParameterError(criteria_entry, "strength " + strength + " of '" + name +
                                                   "' must be positive (" +
                                                   (name == "max_principal_stress" ? "Pa" : "J/m^3") +
                                                   ")");
          criteria.push_back(criterion);
        }
    }
  } // namespace parameters

  // ------------------------------------------------------------------ CellStates

  template <int dim>
  CellStates<dim>::CellStates(const CellStates &other)
  {
    *this = other;
  }

  template <int dim>
  CellStates<dim> &
  CellStates<dim>::operator=(const CellStates &other)
  {
    if (this == &other)
      return *this;
    constants         = other.constants;
    has_criteria      = other.has_criteria;
    states            = other.states;
    converted_at      = other.converted_at;
    damage_of         = other.damage_of;
    n_converted_cells = other.n_converted_cells;
    tria              = other.tria;
    zones.clear();
    for (const auto &z : other.zones)
      zones.push_back(
        Zone{z.material_ids, z.expression, make_indicator<dim>(z.expression, constants)});
    return *this;
  }

  template <int dim>
  void
  CellStates<dim>::set_zones(const parameters::Rupture &prm,
                             const std::map<std::string, double> &constants_in)
  {
    constants    = constants_in;
    has_criteria = !prm.criteria.empty();
    zones.clear();
    for (const auto &z : prm.zones)
      zones.push_back(Zone{z.material_ids, z.indicator, make_indicator<dim>(z.indicator, constants)});
  }

  template <int dim>
  void
  CellStates<dim>::check_against_mesh(const MeshCensus &census) const
  {
    for (const auto &z : zones)
      require_in_mesh(z.material_ids, census, zones_entry);
  }

  template <int dim>
  void
  CellStates<dim>::initialize(const Triangulation<dim>                        &tria,
                              const std::function<bool(types::material_id)> &is_fluid_material)
  {
    this->tria = &tria;
    states.assign(tria.n_active_cells(), CellState::solid);
    converted_at.assign(tria.n_active_cells(), -1.);
    damage_of.assign(tria.n_active_cells(), 0.);
    n_converted_cells = 0;
    for (const auto &cell : tria.active_cell_iterators())
      if (is_fluid_material(cell->material_id()))
        states[cell->active_cell_index()] = CellState::fluid;
  }

  template <int dim>
  double
  CellStates<dim>::indicator(const typename Triangulation<dim>::active_cell_iterator &cell,
                             const Point<dim> &centre, const double t) const
  {
    double value = std::numeric_limits<double>::infinity();
    for (const auto &z : zones)
      if (std::find(z.material_ids.begin(), z.material_ids.end(), cell->material_id()) !=
          z.material_ids.end())
        {
          z.phi->set_time(t);
          value = std::min(value, z.phi->value(centre));
        }
    return value;
  }

  template <int dim>
  std::vector<unsigned int>
  CellStates<dim>::update_ghosts()
  {
    // A ghost's conversion time says all: -1 intact (or fluid from the start), else the
    // time it converted; the damage is read on own cells only.
    std::vector<unsigned int> converted;
    if (Utilities::MPI::n_mpi_processes(tria->get_communicator()) == 1)
      return converted;
    GridTools::exchange_cell_data_to_ghosts<double, Triangulation<dim>>(
      *tria,
      [this](const typename Triangulation<dim>::active_cell_iterator &cell) {
        return converted_at[cell->active_cell_index()];
      },
      [this, &converted](const typename Triangulation<dim>::active_cell_iterator &cell,
                         const double                                            t) {
        const unsigned int i = cell->active_cell_index();
        if (t >= 0. && states[i] == CellState::solid)
          {
            states[i]       = CellState::converted;
            converted_at[i] = t;
            converted.push_back(i);
          }
      });
    return converted;
  }

  template <int dim>
  std::vector<unsigned int>
  CellStates<dim>::convert(const Triangulation<dim> &tria, const double t)
  {
    std::vector<unsigned int> converted;
    if (zones.empty())
      return converted;
    AssertDimension(states.size(), tria.n_active_cells());
    unsigned int own = 0;
    for (const auto &cell : tria.active_cell_iterators())
      {
        if (!cell->is_locally_owned())
          continue;
        const unsigned int i = cell->active_cell_index();
        if (states[i] != CellState::solid)
          continue; // fluid from the start, or converted already: conversion is monotone
        // The centre in reference coordinates (on curved cells the manifold's centre).
        if (indicator(cell, cell->center(/*respect_manifold=*/true), t) <= 0.)
          {
            states[i]       = CellState::converted;
            converted_at[i] = t;
            converted.push_back(i);
            ++own;
          }
      }
    const std::vector<unsigned int> ghosts = update_ghosts();
    converted.insert(converted.end(), ghosts.begin(), ghosts.end());
    std::sort(converted.begin(), converted.end());
    n_converted_cells += Utilities::MPI::sum(own, tria.get_communicator());
    return converted;
  }

  template <int dim>
  std::vector<unsigned int>
  CellStates<dim>::convert_cells(const std::vector<std::uint64_t> &cells, const double t)
  {
    std::vector<unsigned int> converted;
    if (cells.empty())
      return converted;
    std::vector<std::uint64_t> sorted = cells;
    std::sort(sorted.begin(), sorted.end());
    for (const auto &cell : tria->active_cell_iterators())
      if (cell->is_locally_owned() &&
          std::binary_search(sorted.begin(), sorted.end(), canonical_cell_index(*cell)))
        {
          const unsigned int i = cell->active_cell_index();
          AssertThrow(states[i] == CellState::solid,
                      ExcMessage("cell " + std::to_string(canonical_cell_index(*cell)) +
                                 " is not solid and cannot fail"));
          states[i]       = CellState::converted;
          converted_at[i] = t;
          converted.push_back(i);
        }
    const std::vector<unsigned int> ghosts = update_ghosts();
    converted.insert(converted.end(), ghosts.begin(), ghosts.end());
    std::sort(converted.begin(), converted.end());
    n_converted_cells += cells.size();
    return converted;
  }

  template <int dim>
  double
  CellStates<dim>::first_conversion_time(const Triangulation<dim> &tria, const double t_begin,
                                         const double t_end) const
  {
    if (zones.empty())
      return t_end;
    double first = t_end;
    for (const auto &cell : tria.active_cell_iterators())
      {
        if (!cell->is_locally_owned() || states[cell->active_cell_index()] != CellState::solid)
          continue;
        const Point<dim> centre = cell->center(/*respect_manifold=*/true);
        if (!(indicator(cell, centre, first) <= 0.) || indicator(cell, centre, t_begin) <= 0.)
          continue; // intact until the earliest found so far, or failed already
        double lo = t_begin, hi = first; // phi(lo) > 0 >= phi(hi)
        while (hi - lo > 1e-9 * (t_end - t_begin))
          {
            const double mid = 0.5 * (lo + hi);
            (indicator(cell, centre, mid) <= 0. ? hi : lo) = mid;
          }
        first = hi;
      }
    return Utilities::MPI::min(first, tria.get_communicator());
  }

  // ------------------------------------------------------------------ failure criteria

  template <int dim>
  void
  FailureCriteria<dim>::check_against_mesh(const MeshCensus &census) const
  {
    for (const auto &c : rupture.criteria)
      require_in_mesh(c.material_ids, census, criteria_entry);
  }

  template <int dim>
  void
  FailureCriteria<dim>::initialize(const Triangulation<dim> &tria)
  {
    const unsigned int n_cells = tria.n_active_cells();
    criterion_of.assign(n_cells, -1);
    neighbours.assign(n_cells, {});
    sent_to.clear();
    first_slot_from.clear();
    n_received = 0;
    if (empty())
      return;
    // The cells a neighbourhood may hold: this process's own cells of a criterion (their
    // slot the active cell index), then those of other processes near them.
    struct Candidate
    {
      unsigned int  slot;
      int           criterion;
      Point<dim>    centre;
      double        volume;
      std::uint64_t canonical;
    };
    std::vector<Candidate> candidates;
    for (const auto &cell : tria.active_cell_iterators())
      if (!cell->is_artificial())
        for (unsigned int k = 0; k < rupture.criteria.size(); ++k)
          {
            const auto &ids = rupture.criteria[k].material_ids;
            if (std::find(ids.begin(), ids.end(), cell->material_id()) == ids.end())
              continue;
            const unsigned int i = cell->active_cell_index();
            criterion_of[i]      = static_cast<int>(k);
            if (cell->is_locally_owned())
              candidates.push_back({i, static_cast<int>(k), cell->center(/*respect_manifold=*/true),
                                    cell->measure(), canonical_cell_index(*cell)});
          }
    const double l = rupture.nonlocal_length;
    if (l <= 0.)
      return;
    const std::size_t n_own    = candidates.size();
    const MPI_Comm    comm     = tria.get_communicator();
    const unsigned int n_ranks = Utilities::MPI::n_mpi_processes(comm);
    if (n_ranks > 1)
      {
        // Each process's box of its own cells' centres, to every process; to each, the own
        // cells within l of its box: (canonical index, criterion, centre, volume).
        std::vector<double> box; // lower corner, upper corner; empty: no own cells
        if (n_own > 0)
          {
            box.assign(dim, std::numeric_limits<double>::max());
            box.resize(2 * dim, -std::numeric_limits<double>::max());
          }
        for (std::size_t c = 0; c < n_own; ++c)
          for (unsigned int d = 0; d < dim; ++d)
            {
              box[d]       = std::min(box[d], candidates[c].centre[d]);
              box[dim + d] = std::max(box[dim + d], candidates[c].centre[d]);
            }
        const std::vector<std::vector<double>> boxes = Utilities::MPI::all_gather(comm, box);
        const unsigned int                     me    = Utilities::MPI::this_mpi_process(comm);
        std::map<unsigned int, std::vector<double>> send;
        for (unsigned int q = 0; q < n_ranks; ++q)
          {
            if (q == me || boxes[q].empty())
              continue;
            for (std::size_t c = 0; c < n_own; ++c)
              {
                bool near = true;
                for (unsigned int d = 0; d < dim; ++d)
                  near = near && candidates[c].centre[d] >= boxes[q][d] - l &&
                         candidates[c].centre[d] <= boxes[q][dim + d] + l;
                if (!near)
                  continue;
                sent_to[q].push_back(candidates[c].slot);
                auto &out = send[q];
                out.push_back(static_cast<double>(candidates[c].canonical)); // < 2^53
                out.push_back(candidates[c].criterion);
                for (unsigned int d = 0; d < dim; ++d)
                  out.push_back(candidates[c].centre[d]);
                out.push_back(candidates[c].volume);
              }
          }
        const auto         received = Utilities::MPI::some_to_some(comm, send);
        const unsigned int stride   = dim + 3;
        for (const auto &[q, data] : received)
          {
            first_slot_from[q] = n_cells + n_received;
            for (std::size_t r = 0; r + stride <= data.size(); r += stride)
              {
                Point<dim> x;
                for (unsigned int d = 0; d < dim; ++d)
                  x[d] = data[r + 2 + d];
                candidates.push_back({n_cells + n_received++, static_cast<int>(data[r + 1]), x,
                                      data[r + 2 + dim], static_cast<std::uint64_t>(data[r])});
              }
          }
      }
    // The bell-shaped weight of nonlocal damage models (Bazant and Jirasek 2002), in the
    // reference configuration: the neighbourhoods are fixed, computed once. The cells
    // within l of a centre come from an R-tree of the centres (O(N log N), where comparing
    // every pair of a layer of 10^5 cells would take 10^10 distances), in canonical order,
    // so that the weighted sums depend neither on the tree nor on the processes.
    for (unsigned int k = 0; k < rupture.criteria.size(); ++k)
      {
        std::vector<std::size_t> members;
        std::vector<Point<dim>>  points;
        for (std::size_t c = 0; c < candidates.size(); ++c)
          if (candidates[c].criterion == static_cast<int>(k))
            {
              members.push_back(c);
              points.push_back(candidates[c].centre);
            }
        const auto               tree = pack_rtree_of_indices(points);
        std::vector<std::size_t> hits;
        for (const std::size_t c : members)
          {
            if (c >= n_own)
              continue; // another process's cell: its owner averages over it
            const Point<dim> &x     = candidates[c].centre;
            Point<dim>        lower = x, upper = x;
            for (unsigned int d = 0; d < dim; ++d)
              {
                lower[d] -= l;
                upper[d] += l;
              }
            hits.clear();
            tree.query(boost::geometry::index::intersects(BoundingBox<dim>({lower, upper})),
                       std::back_inserter(hits));
            std::vector<std::pair<std::uint64_t, std::pair<unsigned int, double>>> near;
            for (const std::size_t h : hits)
              {
                const Candidate &other = candidates[members[h]];
                const double     r2    = x.distance_square(other.centre);
                if (r2 < l * l)
                  near.push_back({other.canonical,
                                  {other.slot,
                                   Utilities::fixed_power<2>(1. - r2 / (l * l)) * other.volume}});
              }
            std::sort(near.begin(), near.end(),
                      [](const auto &a, const auto &b) { return a.first < b.first; });
            auto &list = neighbours[candidates[c].slot];
            for (const auto &entry : near)
              list.push_back(entry.second);
          }
      }
  }

  template <int dim>
  typename FailureCriteria<dim>::Field
  FailureCriteria<dim>::evaluate(const Mapping<dim> &mapping, const DoFHandler<dim> &dof_handler,
                                 const CellStates<dim> &cell_states, const parameters::Solid &solid,
                                 const StateVector &state) const
  {
    require_ghosts(state, "the failure criteria");
    const unsigned int n_cells = dof_handler.get_triangulation().n_active_cells();
    Field              field;
    field.measure.assign(n_cells, 0.);
    field.index.assign(n_cells, 0.);
    if (empty())
      return field;
    AssertDimension(criterion_of.size(), n_cells);
    const FiniteElement<dim>            &fe = dof_handler.get_fe();
    const QGauss<dim>                    quad(fe.degree + 1);
    FEValues<dim>                        fev(mapping, fe, quad, update_gradients | update_JxW_values);
    std::vector<types::global_dof_index> dofs(fe.n_dofs_per_cell());
    // Each process measures its own cells; the nonlocal averages also need those of other
    // processes' cells near its own, which their owners send (initialize() found them):
    // slot n_cells + r is the r-th received, with whether it is intact.
    std::vector<double>                  local(n_cells + n_received, 0.);
    std::vector<unsigned char>           intact(n_cells + n_received, 0);
    for (const auto &cell : dof_handler.active_cell_iterators())
      {
        const unsigned int i = cell->active_cell_index();
        if (criterion_of[i] < 0 || cell_states.state(i) != CellState::solid ||
            !cell->is_locally_owned())
          continue;
        const auto   measure = rupture.criteria[criterion_of[i]].measure;
        const double mu = solid.mu(cell->material_id()), lambda = solid.lambda(cell->material_id());
        fev.reinit(cell);
        cell->get_dof_indices(dofs);
        double sum = 0, volume = 0, largest = -std::numeric_limits<double>::max();
        for (unsigned int q = 0; q < quad.size(); ++q)
          {
            const Tensor<2, dim> F = deformation_gradient_at(fe, fev, q, state, dofs);
            double               value;
            if (measure == parameters::FailureCriterion::Measure::max_principal_stress)
              // eigenvalues() sorts them in descending order
              value = eigenvalues(symmetrize(constitutive::svk_cauchy_stress(F, mu, lambda)))[0];
            else
              {
                // W = lambda/2 (tr E)^2 + mu E:E, E = (F^T F - I) / 2 [J/m^3]
                const SymmetricTensor<2, dim> E =
                  0.5 * (symmetrize(transpose(F) * F) - unit_symmetric_tensor<dim>());
                value = 0.5 * lambda * Utilities::fixed_power<2>(trace(E)) + mu * (E * E);
              }
            sum += value * fev.JxW(q);
            volume += fev.JxW(q);
            largest = std::max(largest, value);
          }
        local[i]  = rupture.quadrature_maximum ? largest : sum / volume;
        intact[i] = 1;
      }
    const MPI_Comm communicator = dof_handler.get_triangulation().get_communicator();
    if (rupture.nonlocal_length > 0. && Utilities::MPI::n_mpi_processes(communicator) > 1)
      {
        std::map<unsigned int, std::vector<double>> send;
        for (const auto &[q, cells] : sent_to)
          for (const unsigned int i : cells)
            {
              send[q].push_back(intact[i]);
              send[q].push_back(local[i]);
            }
        for (const auto &[q, data] : Utilities::MPI::some_to_some(communicator, send))
          {
            unsigned int slot = first_slot_from.at(q);
            for (std::size_t r = 0; r + 2 <= data.size(); r += 2, ++slot)
              {
                intact[slot] = data[r] != 0.;
                local[slot]  = data[r + 1];
              }
          }
      }
    for (const auto &cell : dof_handler.active_cell_iterators())
      {
        const unsigned int i = cell->active_cell_index();
        if (!cell->is_locally_owned() || criterion_of[i] < 0 ||
            cell_states.state(i) != CellState::solid)
          continue;
        double m = local[i];
        if (rupture.nonlocal_length > 0.)
          {
            // over the intact cells of the neighbourhood: a converted cell carries no stress
            double weighted = 0, weight = 0;
            for (const auto &[j, w] : neighbours[i])
              if (intact[j])
                {
                  weighted += w * local[j];
                  weight += w;
                }
            m = weighted / weight; // weight > 0: the cell itself is intact
          }
        field.measure[i] = m;
        field.index[i]   = m / rupture.criteria[criterion_of[i]].strength;
      }
    return field;
  }

  template <int dim>
  void
  FailureCriteria<dim>::accumulate_damage(CellStates<dim> &cell_states, const Field &field,
                                          const double h) const
  {
    if (empty() || rupture.damage_time <= 0.)
      return;
    for (unsigned int i = 0; i < field.index.size(); ++i)
      if (criterion_of[i] >= 0 && cell_states.state(i) == CellState::solid && field.index[i] > 1.)
        cell_states.set_damage(i, std::min(1., cell_states.damage(i) +
                                                 h * (field.index[i] - 1.) / rupture.damage_time));
  }

  template <int dim>
  std::vector<std::uint64_t>
  FailureCriteria<dim>::failing(const Triangulation<dim> &tria, const CellStates<dim> &cell_states,
                                const Field &field) const
  {
    std::vector<std::uint64_t> out;
    if (empty())
      return out;
    const bool          damage = rupture.damage_time > 0.;
    std::vector<double> own; // (index, canonical index) of each own failing cell
    for (const auto &cell : tria.active_cell_iterators())
      {
        if (!cell->is_locally_owned())
          continue;
        const unsigned int i = cell->active_cell_index();
        if ((damage ? cell_states.damage(i) >= 1. : field.index[i] >= 1.) &&
            at_front(cell, cell_states))
          {
            own.push_back(field.index[i]);
            own.push_back(static_cast<double>(canonical_cell_index(*cell))); // < 2^53
          }
      }
    std::vector<std::pair<double, std::uint64_t>> all;
    for (const auto &part : Utilities::MPI::all_gather(tria.get_communicator(), own))
      for (std::size_t r = 0; r + 2 <= part.size(); r += 2)
        all.emplace_back(part[r], static_cast<std::uint64_t>(part[r + 1]));
    // with damage all have d = 1: the most loaded first
    std::sort(all.begin(), all.end(), [](const auto &a, const auto &b) {
      return a.first != b.first ? a.first > b.first : a.second < b.second;
    });
    for (const auto &entry : all)
      out.push_back(entry.second);
    return out;
  }

  template <int dim>
  bool
  FailureCriteria<dim>::at_front(const typename Triangulation<dim>::active_cell_iterator &cell,
                                 const CellStates<dim> &cell_states) const
  {
    const unsigned int i = cell->active_cell_index();
    if (criterion_of[i] < 0 || cell_states.state(i) != CellState::solid)
      return false;
    // A face shared with a fluid cell (the states before this step's conversions).
    for (const unsigned int f : cell->face_indices())
      if (!cell->at_boundary(f))
        {
          if (cell->neighbor(f)->is_active())
            {
              if (cell_states.is_fluid(cell->neighbor(f)->active_cell_index()))
                return true;
            }
          else // a finer neighbour: the cells on the face's children
            for (unsigned int c = 0; c < cell->face(f)->n_children(); ++c)
              if (cell_states.is_fluid(cell->neighbor_child_on_subface(f, c)->active_cell_index()))
                return true;
        }
    return false;
  }

  template <int dim>
  std::pair<double, double>
  FailureCriteria<dim>::front_state(const Triangulation<dim> &tria, const CellStates<dim> &cell_states,
                                    const Field &field) const
  {
    // 0 also where every cell at the front is in compression (sigma_1 < 0): nothing grows.
    std::pair<double, double> largest(0., 0.);
    if (empty())
      return largest;
    for (const auto &cell : tria.active_cell_iterators())
      if (cell->is_locally_owned() && at_front(cell, cell_states))
        {
          const unsigned int i = cell->active_cell_index();
          largest.first        = std::max(largest.first, field.index[i]);
          largest.second       = std::max(largest.second, cell_states.damage(i));
        }
    largest.first  = Utilities::MPI::max(largest.first, tria.get_communicator());
    largest.second = Utilities::MPI::max(largest.second, tria.get_communicator());
    return largest;
  }

  // ------------------------------------------------------------------ start pressure

  namespace
  {
    /** The pressures of single cells of a state: the cell mean of p, the mean normal stress
     *  of the solid there, and setting p to a constant on a cell. */
    template <int dim>
    class CellPressure
    {
    public:
      CellPressure(const Mapping<dim> &mapping, const FiniteElement<dim> &fe)
        : fe(fe)
        , quad(fe.degree + 1)
        , fev(mapping, fe, quad, update_values | update_gradients | update_JxW_values)
        , dofs(fe.n_dofs_per_cell())
      {
        for (unsigned int i = 0; i < fe.n_dofs_per_cell(); ++i)
          if (fe.system_to_component_index(i).first == pc)
            p_local.push_back(i);
      }

      /** (1/|K|) int_K p dX [Pa]. */
      double
      mean(const typename DoFHandler<dim>::active_cell_iterator &cell, const StateVector &state)
      {
        return cell_mean(cell, [&](const unsigned int q) {
          double p = 0;
          for (const unsigned int i : p_local)
            p += state[dofs[i]] * fev.shape_value(i, q);
          return p;
        });
      }

      /** The solid state's mean normal stress -tr(sigma)/dim [Pa], cell mean, with the
       *  St. Venant-Kirchhoff Cauchy stress sigma (aortic/constitutive.h). */
      double
      solid(const typename DoFHandler<dim>::active_cell_iterator &cell, const StateVector &state,
            const parameters::Solid &material)
      {
        const double mu = material.mu(cell->material_id());
        const double lambda = material.lambda(cell->material_id());
        return cell_mean(cell, [&](const unsigned int q) {
          const Tensor<2, dim> F = deformation_gradient_at(fe, fev, q, state, dofs);
          return -trace(constitutive::svk_cauchy_stress(F, mu, lambda)) / dim;
        });
      }

      /** p = p0 [Pa] on the cell: the L2 projection onto the cell's pressure space, which
       *  holds the constants, so that it is exact: M c = int p0 phi_a. */
      void
      set(const typename DoFHandler<dim>::active_cell_iterator &cell, const double p0,
          StateVector &state)
      {
        fev.reinit(cell);
        cell->get_dof_indices(dofs);
        const unsigned int np = p_local.size();
        FullMatrix<double> M(np, np), M_inv(np, np);
        Vector<double>     b(np), c(np);
        for (unsigned int q = 0; q < quad.size(); ++q)
          for (unsigned int a = 0; a < np; ++a)
            {
              const double phi_a = fev.shape_value(p_local[a], q);
              b[a] += p0 * phi_a * fev.JxW(q);
              for (unsigned int k = 0; k < np; ++k)
                M(a, k) += phi_a * fev.shape_value(p_local[k], q) * fev.JxW(q);
            }
        M_inv.invert(M);
        M_inv.vmult(c, b);
        for (unsigned int a = 0; a < np; ++a)
          state[dofs[p_local[a]]] = c[a];
      }

    private:
      static constexpr unsigned int pc = 2 * dim; // the pressure component

      template <typename Integrand>
      double
      cell_mean(const typename DoFHandler<dim>::active_cell_iterator &cell, const Integrand &f)
      {
        fev.reinit(cell);
        cell->get_dof_indices(dofs);
        double integral = 0, measure = 0;
        for (unsigned int q = 0; q < quad.size(); ++q)
          {
            integral += f(q) * fev.JxW(q);
            measure += fev.JxW(q);
          }
        return integral / measure;
      }

      const FiniteElement<dim>            &fe;
      const QGauss<dim>                    quad;
      FEValues<dim>                        fev;
      std::vector<types::global_dof_index> dofs;
      std::vector<unsigned int>            p_local; // the cell's pressure shape functions
    };
  } // namespace

  template <int dim>
  void
  initialize_converted_pressure(const Mapping<dim> &mapping, const DoFHandler<dim> &dof_handler,
                                const CellStates<dim>           &cell_states,
                                const std::vector<unsigned int> &converted,
                                const parameters::Solid &solid, StateVector &state)
  {
    // Collective: a process may have none of the fresh cells.
    require_ghosts(state, "the converted cells' start pressure");
    CellPressure<dim> pressure(mapping, dof_handler.get_fe());
    const unsigned int n_cells = dof_handler.get_triangulation().n_active_cells();
    std::vector<typename DoFHandler<dim>::active_cell_iterator> cell_of(n_cells);
    for (const auto &cell : dof_handler.active_cell_iterators())
      cell_of[cell->active_cell_index()] = cell;
    std::vector<char> fresh(cell_states.size(), 0);
    for (const unsigned int i : converted)
      fresh[i] = 1;

    // What the sweeps below read, from the process that owns each freshly converted cell:
    // the solid's pressure in it, and per face with a fluid neighbour the face's measure
    // and either that neighbour's mean pressure (fluid before this conversion; a ghost's
    // from the ghost values) or, for a fresh neighbour, its canonical index. These
    // records, a few numbers per fresh cell, go to every process, which runs the sweeps
    // alike, in canonical order, as one process would.
    // A record: canonical index, solid pressure, number of faces, then per face
    // (1 fresh / 0 known, canonical index / mean pressure, face measure).
    std::vector<double> own;
    for (const unsigned int i : converted)
      {
        const auto &cell = cell_of[i];
        if (!cell->is_locally_owned())
          continue;
        own.push_back(static_cast<double>(canonical_cell_index(*cell))); // < 2^53
        own.push_back(pressure.solid(cell, state, solid));
        const std::size_t count = own.size();
        own.push_back(0);
        for (const unsigned int f : cell->face_indices())
          {
            if (cell->at_boundary(f) || !cell->neighbor(f)->is_active())
              continue;
            const unsigned int j = cell->neighbor(f)->active_cell_index();
            if (!cell_states.is_fluid(j))
              continue;
            if (fresh[j])
              {
                own.push_back(1);
                own.push_back(static_cast<double>(canonical_cell_index(*cell_of[j])));
              }
            else
              {
                own.push_back(0);
                own.push_back(pressure.mean(cell_of[j], state));
              }
            own.push_back(cell->face(f)->measure());
            own[count] += 1;
          }
      }
    struct FreshCell
    {
      double                                        solid_pressure;
      std::vector<std::tuple<bool, double, double>> faces; // fresh?, canonical / p, |f|
    };
    std::map<std::uint64_t, FreshCell> cells; // in canonical order
    const MPI_Comm communicator = dof_handler.get_triangulation().get_communicator();
    for (const auto &part : Utilities::MPI::all_gather(communicator, own))
      for (std::size_t r = 0; r < part.size();)
        {
          FreshCell          &c = cells[static_cast<std::uint64_t>(part[r])];
          c.solid_pressure        = part[r + 1];
          const unsigned int n_faces = static_cast<unsigned int>(part[r + 2]);
          r += 3;
          for (unsigned int k = 0; k < n_faces; ++k, r += 3)
            c.faces.emplace_back(part[r] != 0., part[r + 1], part[r + 2]);
        }

    std::map<std::uint64_t, double> known_fresh; // freshly converted cells with a value
    auto neighbour_value = [&](const FreshCell &c, double &value) {
      // Face-weighted mean over the neighbours whose pressure is known:
      // p = sum_f |f| p_N(f) / sum_f |f|.
      double weighted = 0, weight = 0;
      for (const auto &[is_fresh, what, area] : c.faces)
        {
          double pj;
          if (!is_fresh)
            pj = what;
          else if (const auto k = known_fresh.find(static_cast<std::uint64_t>(what));
                   k != known_fresh.end())
            pj = k->second;
          else
            continue;
          weighted += area * pj;
          weight += area;
        }
      if (weight == 0)
        return false;
      value = weighted / weight;
      return true;
    };
    // Sweeps: a freshly converted cell takes the value of its known neighbours; repeat until
    // nothing changes, so that a converted region connected to the lumen gets its pressure.
    std::vector<std::uint64_t> pending;
    for (const auto &entry : cells)
      pending.push_back(entry.first);
    for (bool progress = true; progress && !pending.empty();)
      {
        progress = false;
        std::vector<std::uint64_t> still;
        for (const std::uint64_t c : pending)
          {
            double value;
            if (neighbour_value(cells.at(c), value))
              {
                known_fresh[c] = value;
                progress       = true;
              }
            else
              still.push_back(c);
          }
        pending.swap(still);
      }
    // A region cut off from the lumen starts from the solid's own pressure.
    for (const std::uint64_t c : pending)
      known_fresh[c] = cells.at(c).solid_pressure;

    // Each process its own cells' pressure unknowns (a cell's own: the pressure is
    // discontinuous), then the ghosts.
    for (const unsigned int i : converted)
      if (cell_of[i]->is_locally_owned())
        pressure.set(cell_of[i], known_fresh.at(canonical_cell_index(*cell_of[i])), state);
    state.update_ghost_values();
  }

  template <int dim>
  void
  CellStates<dim>::save(std::ostream &out) const
  {
    // (canonical index, state, conversion time, damage) of each own cell, to the first
    // process, which writes them in canonical order: the layout does not depend on the
    // processes.
    std::vector<double> own;
    for (const auto &cell : tria->active_cell_iterators())
      if (cell->is_locally_owned())
        {
          const unsigned int i = cell->active_cell_index();
          own.insert(own.end(), {static_cast<double>(canonical_cell_index(*cell)),
                                 static_cast<double>(states[i]), converted_at[i], damage_of[i]});
        }
    const MPI_Comm communicator = tria->get_communicator();
    const auto     parts        = Utilities::MPI::gather(communicator, own, 0);
    if (Utilities::MPI::this_mpi_process(communicator) != 0)
      return;
    const std::uint64_t    n = tria->n_global_active_cells();
    std::vector<CellState> all_states(n, CellState::solid);
    std::vector<double>    all_times(n, -1.), all_damage(n, 0.);
    std::uint64_t          seen = 0;
    for (const auto &part : parts)
      for (std::size_t r = 0; r + 4 <= part.size(); r += 4, ++seen)
        {
          const auto c  = static_cast<std::uint64_t>(part[r]);
          all_states[c] = static_cast<CellState>(static_cast<unsigned char>(part[r + 1]));
          all_times[c]  = part[r + 2];
          all_damage[c] = part[r + 3];
        }
    AssertThrow(seen == n, ExcMessage("the cells' owners did not send every cell"));
    out.write(reinterpret_cast<const char *>(&n), sizeof n);
    out.write(reinterpret_cast<const char *>(all_states.data()), n * sizeof(CellState));
    out.write(reinterpret_cast<const char *>(all_times.data()), n * sizeof(double));
    out.write(reinterpret_cast<const char *>(all_damage.data()), n * sizeof(double));
  }

  template <int dim>
  void
  CellStates<dim>::load(std::istream &in)
  {
    std::uint64_t n = 0;
    in.read(reinterpret_cast<char *>(&n), sizeof n);
    if (!in || n != tria->n_global_active_cells())
      throw std::runtime_error("the checkpoint has cell states for " + std::to_string(n) +
                               " cells, the mesh has " +
                               std::to_string(tria->n_global_active_cells()));
    // The whole list passes by (the file's small part is read whole on every process);
    // each process keeps its own cells' and its ghosts'.
    std::vector<CellState> all_states(n);
    std::vector<double>    all_times(n), all_damage(n);
    in.read(reinterpret_cast<char *>(all_states.data()), n * sizeof(CellState));
    in.read(reinterpret_cast<char *>(all_times.data()), n * sizeof(double));
    in.read(reinterpret_cast<char *>(all_damage.data()), n * sizeof(double));
    if (!in)
      throw std::runtime_error("the checkpoint ends inside the cell states");
    for (const auto &cell : tria->active_cell_iterators())
      if (!cell->is_artificial())
        {
          const unsigned int  i = cell->active_cell_index();
          const std::uint64_t c = canonical_cell_index(*cell);
          states[i]             = all_states[c];
          converted_at[i]       = all_times[c];
          damage_of[i]          = all_damage[c];
        }
    n_converted_cells = static_cast<unsigned int>(
      std::count(all_states.begin(), all_states.end(), CellState::converted));
  }

  // ------------------------------------------------------------------ functionals

  template <int dim>
  RuptureFunctionals
  compute_rupture_functionals(const Mapping<dim> &mapping, const DoFHandler<dim> &dof_handler,
                              const CellStates<dim> &cell_states, const StateVector &state,
                              const unsigned int vessel_axis)
  {
    AssertIndexRange(vessel_axis, dim);
    require_ghosts(state, "the rupture functionals");
    RuptureFunctionals out;
    out.converted_cells = cell_states.n_converted();
    if (out.converted_cells == 0)
      return out;
    const FiniteElement<dim> &fe = dof_handler.get_fe();
    const unsigned int        n  = fe.n_dofs_per_cell();
    // On a parallelogram cell, J = det(I + grad u) with u in Q_k is a polynomial of degree
    // <= dim k - 1 in each variable, which k + 1 Gauss points per direction (exact to degree
    // 2k + 1) integrate exactly for k = 2 in 2D and 3D. The minimum is taken at the points
    // of the assembly's det F check, so min_J_converted compares with min_J_fluid/solid.
    const QGauss<dim>                    quad(fe.degree + 1);
    const Quadrature<dim>                samples = det_F_sample_points<dim>(fe.degree);
    FEValues<dim>                        fev(mapping, fe, quad, update_gradients | update_JxW_values);
    FEValues<dim>                        fev_J(mapping, fe, samples, update_gradients);
    std::vector<types::global_dof_index> dofs(n);
    double                               min_J = std::numeric_limits<double>::max();
    std::vector<std::pair<double, double>> ranges; // along the axis, of the converted cells [m]
    out.front_position = -std::numeric_limits<double>::max();
    // Each process its own converted cells, then over the processes (the ranges gathered).
    for (const auto &cell : dof_handler.active_cell_iterators())
      {
        if (!cell->is_locally_owned() ||
            cell_states.state(cell->active_cell_index()) != CellState::converted)
          continue;
        out.front_position =
          std::max(out.front_position, cell->center(/*respect_manifold=*/true)[vessel_axis]);
        std::pair<double, double> range(std::numeric_limits<double>::max(),
                                        -std::numeric_limits<double>::max());
        for (const unsigned int v : cell->vertex_indices())
          {
            range.first  = std::min(range.first, cell->vertex(v)[vessel_axis]);
            range.second = std::max(range.second, cell->vertex(v)[vessel_axis]);
          }
        ranges.push_back(range);
        fev.reinit(cell);
        fev_J.reinit(cell);
        cell->get_dof_indices(dofs);
        for (unsigned int q = 0; q < quad.size(); ++q)
          {
            const double J = determinant(deformation_gradient_at(fe, fev, q, state, dofs));
            // |x(K)| = int_K det F dX: the measure of the deformed cell.
            out.area_reference += fev.JxW(q);
            out.area_current += J * fev.JxW(q);
          }
        for (unsigned int q = 0; q < samples.size(); ++q)
          min_J = std::min(min_J, determinant(deformation_gradient_at(fe, fev_J, q, state, dofs)));
      }
    const MPI_Comm communicator = dof_handler.get_triangulation().get_communicator();
    if (Utilities::MPI::n_mpi_processes(communicator) > 1)
      {
        out.area_reference = Utilities::MPI::sum(out.area_reference, communicator);
        out.area_current   = Utilities::MPI::sum(out.area_current, communicator);
        min_J              = Utilities::MPI::min(min_J, communicator);
        out.front_position = Utilities::MPI::max(out.front_position, communicator);
        std::vector<double> own;
        for (const auto &[a, b] : ranges)
          own.insert(own.end(), {a, b});
        ranges.clear();
        for (const auto &part : Utilities::MPI::all_gather(communicator, own))
          for (std::size_t r = 0; r + 2 <= part.size(); r += 2)
            ranges.emplace_back(part[r], part[r + 1]);
      }
    out.min_J_converted = min_J;
    // The union of the ranges: sorted by start, overlapping ranges merged.
    std::sort(ranges.begin(), ranges.end());
    double covered_to = -std::numeric_limits<double>::max();
    for (const auto &[a, b] : ranges)
      {
        out.converted_length += std::max(0., b - std::max(a, covered_to));
        covered_to = std::max(covered_to, b);
      }
    return out;
  }

  template class CellStates<2>;
  template class CellStates<3>;
  template class FailureCriteria<2>;
  template class FailureCriteria<3>;
  template void
  initialize_converted_pressure<2>(const Mapping<2> &, const DoFHandler<2> &, const CellStates<2> &,
                                   const std::vector<unsigned int> &, const parameters::Solid &,
                                   StateVector &);
  template void
  initialize_converted_pressure<3>(const Mapping<3> &, const DoFHandler<3> &, const CellStates<3> &,
                                   const std::vector<unsigned int> &, const parameters::Solid &,
                                   StateVector &);
  template RuptureFunctionals
  compute_rupture_functionals<2>(const Mapping<2> &, const DoFHandler<2> &, const CellStates<2> &,
                                 const StateVector &, unsigned int);
  template RuptureFunctionals
  compute_rupture_functionals<3>(const Mapping<3> &, const DoFHandler<3> &, const CellStates<3> &,
                                 const StateVector &, unsigned int);
} // namespace aortic
