// Failure computed from the solution (Rupture/Failure criteria) on the paper's layered channel
// (layered_channel.h) with its entry tear, the fluid at rest and the walls clamped on their
// outer surfaces and ends: the lumen's pressure is the outlet's, p(t) = -Q (1 - cos(pi t/T))/2
// (a Windkessel with R_p = 0, P_c = P_ref = -Q and a ramp of T; a suction, so that the wall
// is in tension). The wall is then in uniaxial strain (u_x = 0, F = diag(1, lambda_y)) with
// the Cauchy stress sigma_yy = q(t) = -p(t) in every layer (equilibrium across the layers),
// which is the largest principal stress (sigma_xx = lambda / (lambda + 2 mu) sigma_yy), and
// the St. Venant-Kirchhoff energy W = (lambda + 2 mu) E_yy^2 / 2 with
// lambda_y (lambda + 2 mu)(lambda_y^2 - 1)/2 = q. These are the independent references.
//
//   test_rupture_criteria step      the cell under the tear fails in the step where q reaches
//                                   the strength, not before; then the front moves one cell
//                                   per step, never over an intact cell, and never back
//   test_rupture_criteria below     a strength above the load: nothing converts over 0.3 s,
//                                   and the measure (strain energy density) is the analytic W
//   test_rupture_criteria limit     at most Maximum conversions per step cells per step: the
//                                   step is cut, and at the floor the rest wait
//   test_rupture_criteria damage    rate-limited failure: the damage is the analytic history
//                                   of the index, and the cell fails where it reaches 1
//   test_rupture_criteria refusals  bad criteria refused, naming the entry
//   test_rupture_criteria nonlocal  the nonlocal measure of every cell is the weighted mean
//                                   of its neighbours' cell measures, summed here over all
//                                   pairs of cells (the solver finds them by an R-tree)
#include "common.h"
#include "layered_channel.h"

#include <aortic/rupture.h>
#include <aortic/statistics_table.h>

#include <deal.II/dofs/dof_handler.h>
#include <deal.II/fe/fe_dgp.h>
#include <deal.II/fe/fe_q.h>
#include <deal.II/fe/fe_system.h>
#include <deal.II/fe/mapping_q.h>
#include <deal.II/grid/grid_generator.h>
#include <deal.II/numerics/vector_tools.h>

#include <cmath>
#include <map>
#include <set>

using namespace dealii;
namespace material = aortic::tags::material;

namespace
{
  const std::string walls = "lower_wall, flap, rupturable_layer, outer_wall, entry_tear";
  const double      Q     = 2000.; // Pa, the suction at full load
  const double      T     = 0.1;   // s, its ramp
  const double      dt    = 4e-3;  // s

  double
  load(const double t) // q(t) [Pa], the tension sigma_yy in the wall
  {
    return t < T ? Q * 0.5 * (1. - std::cos(M_PI * t / T)) : Q;
  }

  // The paper's channel with the inflow off, the outer surfaces clamped, the outlet's
  // pressure p(t) and the criterion @p criteria; the entry tear fails at t = 0 by its
  // indicator (phi = -1), so that the criterion grows the tear from there.
  std::string
  scene(const std::string &criteria, const double end, const std::string &extra = "",
        const std::string &zones = "entry_tear: -1")
  {
    const std::string clamped =
      "outer_top: 0, 0; outer_bottom: 0, 0; lower_wall_inlet_end: 0, 0; "
      "lower_wall_outlet_end: 0, 0; flap_inlet_end: 0, 0; flap_outlet_end: 0, 0; "
      "layer_inlet_end: 0, 0; layer_outlet_end: 0, 0; outer_wall_inlet_end: 0, 0; "
      "outer_wall_outlet_end: 0, 0";
    std::ostringstream q;
    q << Q;
    return layered_channel::parameters(walls, "fluid", zones, end, R"(
subsection Boundary conditions
  set Velocity = inlet: 0, 0; )" + clamped + R"(
  set Displacement = inlet: 0, 0; outlet: 0, 0; )" + clamped + R"(
  set Windkessel = outlet: 0, 1e-9, 1000, -)" + q.str() + R"(
  set Windkessel ramp time = )" + std::to_string(T) + R"(
end
subsection Time
  set Time step = )" + std::to_string(dt) + R"(
  set Minimum time step = 1e-3
end
subsection Rupture
  set Failure criteria = )" + criteria + R"(
end
)" + extra,
                                       0.);
  }

  std::unique_ptr<aortic::FSIProblem<2>>
  run(const std::string &text, const std::string &dir)
  {
    auto prm             = parameters_from(text);
    prm.output.directory = dir;
    auto problem         = std::make_unique<aortic::FSIProblem<2>>(prm);
    layered_channel::make_mesh(problem->get_triangulation(), true);
    problem->setup();
    problem->run();
    return problem;
  }

  // The rupturable layer's cells by their centre's x [m], in order.
  std::map<double, unsigned int>
  layer_cells(aortic::FSIProblem<2> &p)
  {
    std::map<double, unsigned int> out;
    for (const auto &cell : p.get_triangulation().active_cell_iterators())
      if (cell->material_id() == material::rupturable_layer)
        out[cell->center()[0]] = cell->active_cell_index();
    return out;
  }

  // The uniaxial-strain St. Venant-Kirchhoff energy at tension q [J/m^3] (header).
  double
  energy(const double q, const double E, const double nu)
  {
    const double mu = E / (2 * (1 + nu)), lambda = 2 * nu * mu / (1 - 2 * nu), M = lambda + 2 * mu;
    double       l = 1.;
    for (int k = 0; k < 50; ++k) // Newton on f(l) = l M (l^2 - 1)/2 - q
      l -= (l * M * (l * l - 1) / 2 - q) / (M * (3 * l * l - 1) / 2);
    return M / 2 * std::pow((l * l - 1) / 2, 2);
  }

  // --------------------------------------------------------------------------------------
  // The strength is q at the middle of the step from 0.052 s to 0.056 s: q is 5.6 % below it
  // at 0.052 s and 5.5 % above at 0.056 s, margins far beyond what the tear's edge changes in
  // the layer's cell mean (the flap's sigma_xx differs from the tear fluid's by 8 % of q over
  // 0.1 mm, beside cells 2 mm long) and beyond the quasi-static error (the wall's periods
  // are far below T). So the cell under the tear (x = 0.025 m) converts at exactly 0.056 s,
  // and no cell before. The stress is then above the strength along the whole layer, and a
  // cell may fail only once a face neighbour is fluid: the front moves exactly one cell per
  // step each way, cell k converting at 0.056 s + |k| dt; a front that jumped over intact
  // cells, or a criterion that ignored the front, would convert them earlier.
  int
  step()
  {
    const double strength = load(0.054);
    std::ostringstream c;
    c << "rupturable_layer: max_principal_stress, " << std::setprecision(12) << strength;
    auto p = run(scene(c.str(), 0.08), "rupture_criteria_step");
    CHECK(load(0.052) < 0.95 * strength && load(0.056) > 1.05 * strength,
          "the strength is reached inside the step to 0.056 s, 5 % from either end");
    const auto &states = p->get_cell_states();
    const auto  cells  = layer_cells(*p);
    int         checked = 0;
    for (const auto &[x, i] : cells)
      {
        const int    k        = static_cast<int>(std::lround((x - 0.025) / 0.002));
        const double expected = 0.056 + std::abs(k) * dt;
        const double got      = states.conversion_time(i);
        if (expected <= 0.08 + 1e-9)
          {
            if (std::abs(got - expected) > 1e-9)
              {
                std::cerr << "cell at x = " << x << " m converted at " << got << " s, expected "
                          << expected << " s" << std::endl;
                CHECK(false, "the front moves one cell per step from the tear");
              }
            ++checked;
          }
        else
          CHECK(states.state(i) == aortic::CellState::solid,
                "a cell the front has not reached by 0.08 s is intact (x = " << x << " m)");
      }
    CHECK(checked == 13, "13 cells converted: the one under the tear and 6 each way (" << checked
                                                                                       << ")");
    // Monotone, and nothing else failed: the table's converted cells never decrease, and are
    // the tear (1) plus the layer's cells converted by each time.
    const auto table = aortic::read_statistics_table("rupture_criteria_step/statistics.txt");
    const auto time  = aortic::table_column(table, "time");
    const auto n     = aortic::table_column(table, "converted_cells");
    const auto front = aortic::table_column(table, "front_position");
    const auto span  = aortic::table_column(table, "converted_length");
    for (unsigned int r = 0; r < time.size(); ++r)
      {
        const int layer = time[r] < 0.056 - 1e-9 ? 0 : 1 + 2 * static_cast<int>(std::lround((time[r] - 0.056) / dt));
        CHECK(static_cast<int>(n[r]) == 1 + layer,
              "converted cells at t = " << time[r] << " s: the tear and " << layer);
        if (r > 0)
          CHECK(n[r] >= n[r - 1], "conversion is monotone at t = " << time[r] << " s");
        // the front's x is the furthest converted centre, the length the tear's 2 mm plus
        // the layer's converted cells' (the layer's cells under the tear overlap it)
        const double reach = 0.025 + std::max(0, (layer - 1) / 2) * 0.002;
        CHECK(std::abs(front[r] - reach) < 1e-12, "front_position = " << front[r] << " m at t = " << time[r]);
        CHECK(std::abs(span[r] - 0.002 * std::max(1, layer)) < 1e-12,
              "converted_length = " << span[r] << " m at t = " << time[r]);
      }
    return 0;
  }

  // --------------------------------------------------------------------------------------
  // Strength 1.2 W(Q): the load stays below it, so over 0.3 s (75 steps, the ramp and 0.2 s
  // at full load) nothing converts but the tear. The measure is the analytic W to 0.1 %
  // (measured: 0.03 %) in the cells 4 mm or more from the tear and the clamped ends: the
  // wall's deformation is linear in y in every layer, which Q2 holds exactly, so there the
  // error is the Newton tolerance's and the fluid's residual motion. Next to the tear's
  // edges and the ends (u = 0 on the whole end face, where the uniaxial state has u_y != 0)
  // it is perturbed by about 1 % (measured 0.9 % and 1.4 %); the largest index at the front
  // (the two cells beside the tear) is checked to 5 %.
  int
  below()
  {
    const double W        = energy(Q, 4e5, 0.48);
    const double strength = 1.2 * W;
    std::ostringstream c;
    c << "rupturable_layer: strain_energy_density, " << std::setprecision(12) << strength;
    auto p = run(scene(c.str(), 0.3), "rupture_criteria_below");
    CHECK(p->get_cell_states().n_converted() == 1, "only the tear converted over 0.3 s");
    const auto field = p->failure_field(p->get_solution());
    for (const auto &[x, i] : layer_cells(*p))
      if (std::abs(x - 0.025) > 0.004 && x > 0.004 && x < 0.046)
        CHECK(std::abs(field.measure[i] / W - 1.) < 1e-3,
              "W at x = " << x << " m: " << field.measure[i] << " J/m^3, analytic " << W);
    const auto table = aortic::read_statistics_table("rupture_criteria_below/statistics.txt");
    const auto index = aortic::table_column(table, "front_failure_index");
    CHECK(std::abs(index.back() * 1.2 - 1.) < 0.05,
          "the largest failure index at the front " << index.back()
                                                    << " is W(Q)/strength = 1/1.2 to 5 %");
    for (const double i : index)
      CHECK(i < 1., "the failure index stays below 1 (" << i << ")");
    return 0;
  }

  // --------------------------------------------------------------------------------------
  // Maximum conversions per step = 1: after the cell under the tear, two cells (one each way)
  // fail together in every step. The step is cut (4 -> 2 ms), both still fail (the stress is
  // the same on both sides), a further cut would go below the Minimum time step of 2 ms, so
  // one converts and the other waits for the next step. So no two cells share a conversion
  // time, and the table counts the cuts.
  int
  limit()
  {
    const double strength = load(0.054);
    std::ostringstream c;
    c << "rupturable_layer: max_principal_stress, " << std::setprecision(12) << strength;
    auto p = run(scene(c.str(), 0.07,
                       "subsection Rupture\n  set Maximum conversions per step = 1\nend\n"
                       "subsection Time\n  set Minimum time step = 2e-3\nend\n"),
                 "rupture_criteria_limit");
    std::set<double> times;
    unsigned int     converted = 0;
    for (const auto &[x, i] : layer_cells(*p))
      if (p->get_cell_states().state(i) == aortic::CellState::converted)
        {
          ++converted;
          CHECK(times.insert(p->get_cell_states().conversion_time(i)).second,
                "one cell per conversion time (x = " << x << " m)");
        }
    CHECK(converted >= 3, "the front still grows (" << converted << " cells)");
    const auto table = aortic::read_statistics_table("rupture_criteria_limit/statistics.txt");
    double     cuts  = 0;
    for (const double k : aortic::table_column(table, "time_step_cuts"))
      cuts += k;
    CHECK(cuts >= 1, "steps were cut because two cells would fail at once (" << cuts << ")");
    return 0;
  }

  // --------------------------------------------------------------------------------------
  // Damage (Rupture/Damage time tau = 0.02 s), strength Q / 1.25: the index is
  // f(t) = 1.25 q(t) / Q, and every intact cell's damage is d(t_n) = sum over the steps k <= n
  // of dt (f(t_k) - 1)_+ / tau (explicit in time, as the solver accumulates it), computed here
  // from the analytic q. Run to 0.14 s, the cells 4 mm or more from the tear and the ends
  // (their index is q / strength to 0.03 %, see below()) hold that d to 1e-3, below 1, and
  // nothing but the tear has converted: the index passed 1 at 0.0705 s, damage delays the
  // failure. Run to 0.2 s, the cell under the tear converts in the step in which the sum
  // reaches 1, give or take one step: its index is off the analytic one by about 1 % (the
  // tear's edge), which shifts d by about 4 % of its step increment's scale (0.05 per step).
  // Backward Euler steps: with theta < 1 the wall's stress is theta-weighted between the
  // levels while the lumen's pressure is implicit, so the state at t_n carries the wall
  // stress q(t_n) + O((1 - theta) dt q') during the ramp (measured with the shifted
  // Crank-Nicolson scheme: d 3 % above the sum), which the summed history would pick up.
  double
  analytic_damage(const double t_end, const double strength, const double tau)
  {
    double d = 0.;
    for (int k = 1; k * dt <= t_end + 1e-12; ++k)
      d += dt * std::max(0., load(k * dt) / strength - 1.) / tau;
    return d;
  }

  int
  damage()
  {
    const double       strength = Q / 1.25, tau = 0.02;
    std::ostringstream c;
    c << "rupturable_layer: max_principal_stress, " << std::setprecision(12) << strength;
    const std::string extra = "subsection Rupture\n  set Damage time = 0.02\nend\n"
                              "subsection Time\n  set Scheme = backward Euler\nend\n";
    {
      auto p = run(scene(c.str(), 0.14, extra), "rupture_criteria_damage");
      const double d = analytic_damage(0.14, strength, tau);
      CHECK(d > 0.3 && d < 1., "the analytic damage at 0.14 s is " << d);
      CHECK(p->get_cell_states().n_converted() == 1, "only the tear converted by 0.14 s");
      for (const auto &[x, i] : layer_cells(*p))
        if (std::abs(x - 0.025) > 0.004 && x > 0.004 && x < 0.046)
          CHECK(std::abs(p->get_cell_states().damage(i) - d) < 1e-3,
                "damage at x = " << x << " m: " << p->get_cell_states().damage(i));
    }
    auto   p     = run(scene(c.str(), 0.2, extra), "rupture_criteria_damage");
    double cross = 0.;
    for (int k = 1; k * dt <= 0.2 + 1e-12 && cross == 0.; ++k)
      if (analytic_damage(k * dt, strength, tau) >= 1.)
        cross = k * dt;
    double first = 1e9;
    for (const auto &[x, i] : layer_cells(*p))
      if (p->get_cell_states().state(i) == aortic::CellState::converted)
        first = std::min(first, p->get_cell_states().conversion_time(i));
    CHECK(cross > 0. && std::abs(first - cross) <= dt + 1e-9,
          "the first cell fails at " << first << " s, where the damage reaches 1 (" << cross
                                     << " s analytic)");
    return 0;
  }

  // --------------------------------------------------------------------------------------
  int
  refusals()
  {
    const auto refused = [](const std::string &criteria, const std::string &entry,
                            const std::string &extra = "", const bool tear = true) {
      try
        {
          auto prm = parameters_from(scene(criteria, 0.01, extra, tear ? "entry_tear: -1" : ""));
          aortic::FSIProblem<2> problem(prm);
          layered_channel::make_mesh(problem.get_triangulation(), tear);
          problem.setup();
        }
      catch (const aortic::ParameterError &e)
        {
          const std::string what = e.what();
          std::cout << "  refused: " << what << std::endl;
          return what.find(entry) != std::string::npos;
        }
      return false;
    };
    const std::string criteria = "Rupture/Failure criteria";
    CHECK(refused("rupturable_layer: max_stress, 1e3", criteria), "an unknown criterion");
    CHECK(refused("rupturable_layer: max_principal_stress, 0", criteria), "a zero strength");
    CHECK(refused("rupturable_layer: strain_energy_density, -1", criteria), "a negative strength");
    CHECK(refused("rupturable_layer: max_principal_stress", criteria), "a missing strength");
    CHECK(refused("rupturable_layer: max_principal_stress, 1e3; rupturable_layer: "
                  "strain_energy_density, 1",
                  criteria),
          "two criteria on one material");
    CHECK(refused("fluid: max_principal_stress, 1e3", criteria), "a criterion on the fluid");
    CHECK(refused("rupturable_layer: max_principal_stress, 1e3", "Rupture/Nonlocal length",
                  "subsection Rupture\n  set Nonlocal length = -0.001\nend\n"),
          "a negative nonlocal length");
    CHECK(refused("rupturable_layer: max_principal_stress, 1e3", "Rupture/Damage time",
                  "subsection Rupture\n  set Damage time = -1\nend\n"),
          "a negative damage time");
    CHECK(refused("rupturable_layer: max_principal_stress, 1e3", "Rupture/Vessel axis",
                  "subsection Rupture\n  set Vessel axis = z\nend\n"),
          "a vessel along z in 2D");
    CHECK(refused("rupturable_layer: max_principal_stress, 1e3", criteria,
                  "subsection Time\n  set Steady = true\nend\n"),
          "a criterion in a steady run");
    // entry_tear is in the criteria and no cell of the mesh without its tear has it
    CHECK(refused("entry_tear: max_principal_stress, 1e3", criteria, "", false),
          "a criterion on a material that is not in the mesh");
    return 0;
  }
  // --------------------------------------------------------------------------------------
  // A layer of 40 x 4 cells (1 mm, 0.04 x 0.004 m) stretched non-uniformly, u_y = c X^2 Y
  // (strain c X^2 up to 1 %), so that the cell measures differ from cell to cell. The
  // nonlocal measure with l = 5 mm must be sum_j w_ij |K_j| m_j / sum_j w_ij |K_j| over
  // every cell j with |X_i - X_j| < l, w = (1 - r^2/l^2)^2 (Bazant and Jirasek 2002): here
  // by comparing all pairs, to round-off (1e-12 of the largest measure).
  int
  nonlocal()
  {
    Triangulation<2> tria;
    GridGenerator::subdivided_hyper_rectangle(tria, {40, 4}, Point<2>(0, 0), Point<2>(0.04, 0.004));
    for (const auto &cell : tria.active_cell_iterators())
      cell->set_material_id(material::rupturable_layer);
    const FESystem<2> fe(FE_Q<2>(2), 2, FE_Q<2>(2), 2, FE_DGP<2>(1), 1);
    DoFHandler<2>     dof_handler(tria);
    dof_handler.distribute_dofs(fe);
    const MappingQ<2> mapping(2);
    const double      c = 0.01 / (0.04 * 0.04); // 1/m^2
    aortic::StateVector state(dof_handler.n_dofs()); // one process, all DoFs its own
    VectorTools::interpolate(mapping, dof_handler,
                             VectorFunctionFromScalarFunctionObject<2>(
                               [c](const Point<2> &X) { return c * X[0] * X[0] * X[1]; },
                               3, fe.n_components()), // u_y
                             state);
    state.update_ghost_values();
    aortic::CellStates<2> states;
    states.initialize(tria, [](const types::material_id) { return false; });
    aortic::parameters::Solid solid{};
    solid.density        = 1200;  // kg/m^3
    solid.youngs_modulus = 4e5;   // Pa
    solid.poisson_ratio  = 0.48;  // 1
    aortic::parameters::Rupture rupture;
    rupture.criteria = {{{material::rupturable_layer},
                         aortic::parameters::FailureCriterion::Measure::max_principal_stress,
                         1e3}};
    auto field = [&](const double l) {
      rupture.nonlocal_length = l;
      aortic::FailureCriteria<2> criteria;
      criteria.set(rupture);
      criteria.initialize(tria);
      return criteria.evaluate(mapping, dof_handler, states, solid, state).measure;
    };
    const double              l = 0.005; // m
    const std::vector<double> local = field(0.), averaged = field(l);
    double                    largest = 0, worst = 0, smoothed = 0;
    for (const auto &cell : tria.active_cell_iterators())
      {
        double weighted = 0, weight = 0;
        for (const auto &other : tria.active_cell_iterators())
          {
            const double r2 = cell->center().distance_square(other->center());
            if (r2 < l * l)
              {
                const double w = std::pow(1 - r2 / (l * l), 2) * other->measure();
                weighted += w * local[other->active_cell_index()];
                weight += w;
              }
          }
        const unsigned int i = cell->active_cell_index();
        largest              = std::max(largest, std::abs(local[i]));
        worst                = std::max(worst, std::abs(averaged[i] - weighted / weight));
        smoothed             = std::max(smoothed, std::abs(averaged[i] - local[i]));
      }
    std::cout << "  largest cell measure " << largest << " Pa, nonlocal vs all pairs "
              << worst << " Pa, nonlocal vs local up to " << smoothed << " Pa" << std::endl;
    CHECK(largest > 1e3, "the stretched layer is loaded (sigma_1 of kPa)");
    CHECK(smoothed > 1e-2 * largest, "the nonlocal measure differs from the cell's own");
    CHECK(worst <= 1e-12 * largest, "the nonlocal measure is the weighted mean over all pairs");
    return 0;
  }
} // namespace

int
main(int argc, char **argv)
{
  Utilities::MPI::MPI_InitFinalize mpi(argc, argv, 1);
  const std::string mode = argc > 1 ? argv[1] : "";
  if (mode == "step")
    return step();
  if (mode == "below")
    return below();
  if (mode == "limit")
    return limit();
  if (mode == "damage")
    return damage();
  if (mode == "refusals")
    return refusals();
  if (mode == "nonlocal")
    return nonlocal();
  std::cerr << "usage: test_rupture_criteria step|below|limit|damage|refusals|nonlocal"
            << std::endl;
  return 2;
}
