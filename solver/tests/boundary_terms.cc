// The boundary terms of the physiological scene against exact answers.
//
// 1. The spring-dashpot support of a solid boundary (Boundary conditions/Robin support, the
// traction sigma n = -k_s u - c_s du/dt) against the oscillator it makes: a solid block of
// height H on a support of its bottom face, every other face free, set moving upward at
// v0. The block is stiff (its own first mode ~160 rad/s) against the support (1 rad/s), so
// it moves as one body of mass rho H per unit width: m y'' + c_s y' + k_s y = 0 with the
// natural frequency w0 = sqrt(k_s / (rho H)), the damping ratio zeta = c_s / (2 sqrt(k_s
// rho H)), the damped frequency w0 sqrt(1 - zeta^2) and the decay rate zeta w0 of the
// amplitude. Crank-Nicolson with 200 steps per period lengthens the period by (w dt)^2 / 12
// = 8e-5 and conserves the energy of the undamped part; the block's own elasticity shifts
// it by ~(w0 / w_block)^2 = 4e-5. So the period from the upward zero crossings must agree
// with the model within 3e-4 and the decay rate from successive maxima within 1 %; without
// damping the amplitude may change by at most 0.1 % over the run (measured: periods off by
// 1e-4, the decay rate by 3e-4, the undamped amplitude by 2e-9). A support
// on a boundary of fluid cells alone is refused. The same block held instead by the
// foundation of the solid (Solid/Foundation stiffness and damping, -kappa u - eta du/dt per
// volume) with kappa = k_s / H and eta = c_s / H is the same oscillator, and must pass the
// same checks (its force is uniform, so the block's elasticity does not enter at all).
//
// 2. The backflow term (Boundary conditions/Backflow stabilization, -beta rho/2 (v.n)_- v
// on a do-nothing boundary): for a uniform velocity v = (-V, 0) entering a fluid box through
// its outlet of length L, every other term of the steady residual vanishes, and the
// residual tested with v itself (its nodal values) is the power the term takes out,
// beta rho V^3 L / 2, exactly; for v = (+V, 0), leaving, it is 0.
#include "common.h"

#include <aortic/tags.h>

#include <deal.II/grid/grid_generator.h>

#include <cmath>
#include <iomanip>

using namespace dealii;

namespace
{
  struct Oscillation
  {
    double period;     // s, between upward zero crossings
    double decay_rate; // 1/s, ln(A_k / A_k+1) / period
  };

  // A support on a boundary of fluid cells alone is refused when the problem is set up.
  bool
  support_of_fluid_is_refused()
  {
    const aortic::parameters::All prm = parameters_from(R"(
subsection Fluid
  set Material ids = fluid
end
subsection Boundary conditions
  set Robin support = outer_bottom: 1, 0
end
)");
    aortic::FSIProblem<2> problem(prm);
    GridGenerator::subdivided_hyper_cube(problem.get_triangulation(), 2, 0, 1);
    for (const auto &cell : problem.get_triangulation().active_cell_iterators())
      {
        cell->set_material_id(aortic::tags::material::fluid);
        for (const auto &face : cell->face_iterators())
          if (face->at_boundary())
            face->set_boundary_id(aortic::tags::boundary::outer_bottom);
      }
    try
      {
        problem.setup();
      }
    catch (const aortic::ParameterError &e)
      {
        return std::string(e.what()).find("bounds no solid cell") != std::string::npos;
      }
    return false;
  }

  // The steady residual of a fluid box [0, 1]^2 m in the uniform velocity (vx, 0) [m/s],
  // tested with that velocity: R . v [W/m].
  double
  backflow_power(const double beta, const double vx)
  {
    const aortic::parameters::All prm = parameters_from(R"(
subsection Fluid
  set Density = 1000
  set Kinematic viscosity = 3.5e-6
  set Material ids = fluid
end
subsection Boundary conditions
  set Do-nothing outflow = outlet
  set Backflow stabilization = )" + std::to_string(beta) + R"(
end
)");
    aortic::FSIProblem<2> problem(prm);
    GridGenerator::subdivided_hyper_cube(problem.get_triangulation(), 3, 0, 1, true);
    label_box(problem.get_triangulation(),
              [](const Point<2> &) { return aortic::tags::material::fluid; });
    problem.setup();
    set_nodal_velocity_displacement(problem, Functions::ConstantFunction<2>({vx, 0., 0., 0., 0.}),
                                    [](const Point<2> &) { return 1.; });
    aortic::StateVector residual;
    problem.assemble_residual(problem.get_solution(), residual);
    // the nodal values of v alone: zero the displacement and pressure entries
    aortic::StateVector v  = problem.get_solution();
    const auto    &fe      = problem.get_fe();
    std::vector<types::global_dof_index> dofs(fe.n_dofs_per_cell());
    for (const auto &cell : problem.get_dof_handler().active_cell_iterators())
      {
        cell->get_dof_indices(dofs);
        for (unsigned int i = 0; i < dofs.size(); ++i)
          if (fe.system_to_component_index(i).first >= 2)
            v[dofs[i]] = 0;
      }
    return residual * v;
  }

  Oscillation
  oscillate(const double k_s, const double c_s, const double rho, const double height,
            const double v0, const bool foundation)
  {
    // on the support of its bottom, or held by the foundation of every point with the
    // same spring and dashpot per unit width (k_s / H, c_s / H per volume)
    std::ostringstream support, per_volume;
    support << std::setprecision(17) << "outer_bottom: " << k_s << ", " << c_s;
    per_volume << std::setprecision(17) << "  set Foundation stiffness = " << k_s / height
               << "\n  set Foundation damping = " << c_s / height << "\n";
    const std::string text = R"(
subsection Solid
  set Density = )" + std::to_string(rho) + R"(
  set Young's modulus = 1e4
  set Poisson's ratio = 0.3
  set Material ids = bar
)" + (foundation ? per_volume.str() : "") + R"(end
subsection Output
  set Verbose = false
  set Write snapshots = false
end
subsection Newton
  set Relative tolerance = 1e-12
  set Absolute tolerance = 1e-14
end
subsection Time
  set Steady = false
  set Scheme = Crank-Nicolson
end
subsection Boundary conditions
  set Robin support = )" + (foundation ? "" : support.str()) + R"(
end
)";
    const aortic::parameters::All prm = parameters_from(text);
    aortic::FSIProblem<2>         problem(prm);
    auto                         &tria = problem.get_triangulation();
    GridGenerator::subdivided_hyper_rectangle(tria, {2, 2}, Point<2>(0, 0),
                                              Point<2>(height, height));
    for (const auto &cell : tria.active_cell_iterators())
      {
        cell->set_material_id(aortic::tags::material::bar);
        for (const auto &face : cell->face_iterators())
          if (face->at_boundary())
            face->set_boundary_id(face->center()[1] < 1e-12 * height ?
                                    aortic::tags::boundary::outer_bottom :
                                    aortic::tags::boundary::outer_top);
      }
    problem.setup();
    // at rest in place, moving upward at v0
    set_nodal_velocity_displacement(problem, Functions::ConstantFunction<2>({0., v0, 0., 0., 0.}),
                                    [](const Point<2> &) { return 1.; });

    // the block's mean vertical displacement [m] (rigid, so any node's)
    const auto &fe = problem.get_fe();
    auto        mean_uy = [&] {
      double       sum = 0;
      unsigned int n   = 0;
      std::vector<types::global_dof_index> dofs(fe.n_dofs_per_cell());
      for (const auto &cell : problem.get_dof_handler().active_cell_iterators())
        {
          cell->get_dof_indices(dofs);
          for (unsigned int i = 0; i < dofs.size(); ++i)
            if (fe.system_to_component_index(i).first == 3)
              {
                sum += problem.get_solution()[dofs[i]];
                ++n;
              }
        }
      return sum / n;
    };

    const double m = rho * height, w0 = std::sqrt(k_s / m), period = 2 * M_PI / w0;
    const double dt = period / 200;
    std::vector<double> crossings, maxima;
    double              t = 0, y_prev = 0, y_prev2 = 0;
    for (unsigned int step = 1; step <= 3 * 200 + 50; ++step)
      {
        problem.do_time_step(t, t + dt, 0.5);
        t += dt;
        const double y = mean_uy();
        if (y_prev <= 0 && y > 0 && step > 1) // upward crossing, linearly interpolated
          crossings.push_back(t - dt * y / (y - y_prev));
        if (step > 2 && y_prev > y && y_prev >= y_prev2 && y_prev > 0)
          {
            // the parabola through the last three values, at its vertex
            const double a = (y - 2 * y_prev + y_prev2) / 2, b = (y - y_prev2) / 2;
            maxima.push_back(y_prev - b * b / (4 * a));
          }
        y_prev2 = y_prev;
        y_prev  = y;
      }
    AssertThrow(crossings.size() >= 2 && maxima.size() >= 2,
                ExcMessage("the block did not oscillate: " + std::to_string(crossings.size()) +
                           " crossings, " + std::to_string(maxima.size()) + " maxima"));
    Oscillation o;
    o.period     = (crossings.back() - crossings.front()) / (crossings.size() - 1);
    o.decay_rate = std::log(maxima.front() / maxima.back()) / ((maxima.size() - 1) * o.period);
    return o;
  }
} // namespace

int
main(int argc, char **argv)
{
  Utilities::MPI::MPI_InitFinalize mpi(argc, argv, 1);
  const double rho = 1., height = 1., k_s = 1., v0 = 1e-3; // kg/m^3, m, Pa/m, m/s
  const double m = rho * height, w0 = std::sqrt(k_s / m);
  bool         ok = true;
  for (const bool foundation : {false, true})
  for (const double zeta : {0.05, 0.})
    {
      const double      c_s = 2 * zeta * std::sqrt(k_s * m); // Pa s/m
      const Oscillation o   = oscillate(k_s, c_s, rho, height, v0, foundation);
      const double      period = 2 * M_PI / (w0 * std::sqrt(1 - zeta * zeta));
      const double      rate   = zeta * w0;
      std::cout << (foundation ? "foundation" : "support") << ", zeta = " << zeta << ": period "
                << o.period << " s (model " << period
                << " s), decay rate " << o.decay_rate << " 1/s (model " << rate << " 1/s)"
                << std::endl;
      if (std::abs(o.period / period - 1) > 3e-4)
        {
          std::cout << "FAIL: the period is off by more than 3e-4" << std::endl;
          ok = false;
        }
      if (zeta > 0 ? std::abs(o.decay_rate / rate - 1) > 1e-2 :
                     std::abs(o.decay_rate * 3 * period) > 1e-3)
        {
          std::cout << "FAIL: the decay is off the model's" << std::endl;
          ok = false;
        }
    }
  const double rho_f = 1000, V = 0.3, L = 1; // kg/m^3, m/s, m
  for (const double beta : {1., 0.5})
    {
      const double entering = backflow_power(beta, -V), leaving = backflow_power(beta, V);
      const double exact    = beta * rho_f * V * V * V * L / 2;
      std::cout << "backflow, beta = " << beta << ": R.v = " << entering << " W/m entering (exact "
                << exact << "), " << leaving << " W/m leaving (exact 0)" << std::endl;
      if (std::abs(entering - exact) > 1e-10 * exact || std::abs(leaving) > 1e-10 * exact)
        {
          std::cout << "FAIL: the backflow term's power is off" << std::endl;
          ok = false;
        }
    }
  if (std::abs(backflow_power(0., -V)) > 1e-10 * rho_f * V * V * V * L)
    {
      std::cout << "FAIL: without the backflow term a uniform flow has a residual" << std::endl;
      ok = false;
    }
  if (!support_of_fluid_is_refused())
    {
      std::cout << "FAIL: a support on fluid cells alone is not refused" << std::endl;
      ok = false;
    }
  return ok ? 0 : 1;
}
