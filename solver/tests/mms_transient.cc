// Temporal order of the theta scheme with exact solutions that are polynomial in space, so
// that Q2/P1disc represents them exactly and the error at t = T is the time-discretisation
// error alone: a solid (St. Venant-Kirchhoff, mixed v-u form) with u = g(t) (quadratic in X)
// and v = du/dt; a fluid on a fixed mesh with a solenoidal quadratic velocity and a linear
// pressure, both scaled by g(t) = 1 + sin(2t)/2 (t in s); and the same fluid on a moving
// mesh, u = (sin(2t)/2) (0.1 y^2, 0.1 x^2) m, so that the ALE terms (the mesh velocity
// (u - u_old)/dt in the convection, J at both time levels) are part of the check. Sources
// from the strong form (manufactured.h); on the moving mesh they are rational in X, so the
// spatial error is not zero there, but it stays below 1e-8, under the smallest time error
// measured. Expected: backward Euler order 1, Crank-Nicolson and shifted CN
// (theta = 1/2 + dt) order 2, for the largest error over (0, 1 s]. The test asserts the order
// between the two smallest steps within 0.2 of that; observed orders are printed. (The
// pressure, an algebraic variable treated fully implicitly, is not part of the check.)
#include "common.h"
#include "manufactured.h"

#include <aortic/tags.h>

#include <deal.II/base/quadrature_lib.h>
#include <deal.II/fe/fe_values.h>
#include <deal.II/grid/grid_generator.h>
#include <deal.II/numerics/vector_tools.h>

#include <cmath>
#include <iomanip>

using namespace dealii;
using mms::Outer;

namespace
{
  double g(const double t) { return 1. + 0.5 * std::sin(2. * t); }
  double dg(const double t) { return std::cos(2. * t); }
  double d2g(const double t) { return -2. * std::sin(2. * t); }

  const std::string solid_u = "(1+0.5*sin(2*t))*0.05*x*x, (1+0.5*sin(2*t))*0.04*x*y";
  const std::string solid_v = "cos(2*t)*0.05*x*x, cos(2*t)*0.04*x*y";

  // div v = 2x - 2x = 0.
  struct FluidExact : mms::ExactSolution
  {
    std::array<Outer, 2>
    v(const std::array<Outer, 2> &X, double t) const override
    {
      return {g(t) * (X[0] * X[0] + X[1]), g(t) * (-2. * X[0] * X[1] + X[0])};
    }
    std::array<Outer, 2>
    u(const std::array<Outer, 2> &X, double) const override
    {
      return {0. * X[0], 0. * X[0]};
    }
    Outer
    p(const std::array<Outer, 2> &X, double t) const override
    {
      return g(t) * (X[0] - X[1]);
    }
    std::array<double, 2>
    dv_dt(const Point<2> &X, double t) const override
    {
      return {dg(t) * (X[0] * X[0] + X[1]), dg(t) * (-2. * X[0] * X[1] + X[0])};
    }
  };
  const std::string fluid_v = "(1+0.5*sin(2*t))*(x*x+y), (1+0.5*sin(2*t))*(-2*x*y+x)";

  // The fluid above on a moving mesh; incompressibility gets a source (div(J F^-1 v) != 0).
  struct MovingFluidExact : FluidExact
  {
    std::array<Outer, 2>
    u(const std::array<Outer, 2> &X, double t) const override
    {
      const double h = 0.5 * std::sin(2. * t);
      return {h * 0.1 * X[1] * X[1], h * 0.1 * X[0] * X[0]};
    }
    std::array<double, 2>
    du_dt(const Point<2> &X, double t) const override
    {
      const double dh = std::cos(2. * t);
      return {dh * 0.1 * X[1] * X[1], dh * 0.1 * X[0] * X[0]};
    }
  };
  const std::string moving_u = "0.5*sin(2*t)*0.1*y*y, 0.5*sin(2*t)*0.1*x*x";

  enum class Case
  {
    solid,
    fluid,
    fluid_moving_mesh,
    fluid_moving_mesh_supg
  };
  const char *
  name(const Case c)
  {
    return c == Case::solid ? "solid" : c == Case::fluid ? "fluid" :
           c == Case::fluid_moving_mesh ? "fluid on a moving mesh" :
                                          "fluid on a moving mesh with SUPG";
  }

  // Largest error in v (and u) over (0, T], T = 1 s, with n steps of the given scheme.
  std::pair<double, double>
  run(const Case which, const std::string &scheme, const unsigned int n_steps)
  {
    const bool   fluid = which != Case::solid;
    const bool   moving = which == Case::fluid_moving_mesh || which == Case::fluid_moving_mesh_supg;
    const bool   supg   = which == Case::fluid_moving_mesh_supg;
    const double T  = 1.;
    const double dt = T / n_steps;
    std::string  text = R"(
subsection Fluid
  set Density = 1
  set Kinematic viscosity = 0.1
  set Convection stabilization = )" + std::string(supg ? "SUPG" : "none") + R"(
  set Material ids = fluid
end
subsection Solid
  set Density = 1
  set Young's modulus = 26
  set Poisson's ratio = 0.3
  set Material ids = bar
end
subsection Mesh motion
  set Alpha_u = 1
end
subsection Output
  set Verbose = false
  set Write snapshots = false
end
subsection Newton
  set Relative tolerance = 1e-12
  set Absolute tolerance = 1e-13
end
subsection Time
  set Steady = false
  set Scheme = )" + scheme + "\n  set Time step = " + std::to_string(dt) + R"(
end
subsection Boundary conditions
)";
    if (fluid)
      {
        const std::string u = moving ? moving_u : "0, 0";
        text += "  set Velocity = inlet: " + fluid_v + "; channel_wall: " + fluid_v +
                "\n  set Displacement = inlet: " + u + "; channel_wall: " + u + "; outlet: " + u +
                "\nend\n";
      }
    else
      text += "  set Velocity = inlet: " + solid_v + "; channel_wall: " + solid_v +
              "\n  set Displacement = inlet: " + solid_u + "; channel_wall: " + solid_u +
              "\nend\n";

    const aortic::parameters::All prm = parameters_from(text);
    static mms::QuadraticSolid solid_exact(g, dg, d2g);
    static FluidExact         fluid_exact;
    static MovingFluidExact   moving_exact;
    const mms::ExactSolution &ex =
      moving ? static_cast<const mms::ExactSolution &>(moving_exact) :
      fluid  ? static_cast<const mms::ExactSolution &>(fluid_exact) :
               static_cast<const mms::ExactSolution &>(solid_exact);
    const mms::FluidData fd{1., 0.1, 1.};
    aortic::ExtraSources<2> sources;
    const mms::SolidData sd{1., prm.solid.mu(), prm.solid.lambda()};
    if (fluid)
      {
        sources.momentum = [&](const Point<2> &X, double t) {
          return mms::fluid_momentum_source(ex, fd, X, t);
        };
        sources.traction = [&](const Point<2> &X, double t, const Tensor<1, 2> &N) {
          return mms::fluid_outflow_traction(ex, fd, X, t, N, false);
        };
        if (moving)
          {
            sources.mass = [&](const Point<2> &X, double t) {
              return mms::fluid_mass_source(ex, X, t);
            };
            sources.displacement = [&](const Point<2> &X, double t, bool) {
              return mms::mesh_source(ex, fd, X, t);
            };
          }
      }
    else
      sources = mms::solid_sources(ex, sd);
    sources.traction_boundaries = {aortic::tags::boundary::outlet};
    aortic::FSIProblem<2> problem(prm, sources);
    GridGenerator::subdivided_hyper_cube(problem.get_triangulation(), 4, 0, 1, true);
    label_box(problem.get_triangulation(), [fluid](const Point<2> &) {
      return fluid ? aortic::tags::material::fluid : aortic::tags::material::bar;
    });
    problem.setup();

    // Initial state: the exact v and u at t = 0 at the Q2 nodes (the pressure is an
    // algebraic variable, found by the first step).
    mms::AsFunction exact(ex);
    exact.set_time(0.);
    set_nodal_velocity_displacement(problem, exact, [](const Point<2> &) { return 1.; });
    const double theta = problem.get_parameters().time.theta_for(dt);
    Vector<float>   diff(problem.get_triangulation().n_active_cells());
    const QGauss<2> quad(4);
    auto            l2 = [&](const unsigned int first) {
      const ComponentSelectFunction<2> mask(std::make_pair(first, first + 2), 5);
      VectorTools::integrate_difference(problem.get_mapping(), problem.get_dof_handler(), problem.get_solution(),
                                        exact, diff, quad, VectorTools::L2_norm, &mask);
      return VectorTools::compute_global_error(problem.get_triangulation(), diff, VectorTools::L2_norm);
    };
    // max over the time steps of the L2 errors (a single time can hide the order where the
    // error's leading coefficient happens to cross zero).
    std::pair<double, double> max_error(0., 0.);
    for (unsigned int step = 1; step <= n_steps; ++step)
      {
        problem.do_time_step((step - 1) * dt, step * dt, theta);
        exact.set_time(step * dt);
        max_error.first  = std::max(max_error.first, l2(0));
        max_error.second = std::max(max_error.second, l2(2));
      }
    return max_error;
  }

  /** The largest errors (v, u) at each step size, the orders checked. */
  std::vector<std::pair<double, double>>
  study(const Case which, const std::string &scheme, const double expected)
  {
    const bool fluid = which != Case::solid;
    std::cout << "\n" << name(which) << ", " << scheme
              << ": max over t in (0, 1 s] of the errors\n     dt [s]     |v-v_h|_L2  order     |u-u_h|_L2  order\n";
    std::vector<std::pair<double, double>> e;
    for (const unsigned int n : {20u, 40u, 80u, 160u})
      {
        e.push_back(run(which, scheme, n));
        std::cout << std::setw(11) << 1. / n << std::scientific << std::setprecision(3)
                  << std::setw(15) << e.back().first;
        if (e.size() > 1)
          std::cout << std::fixed << std::setprecision(2) << std::setw(7)
                    << std::log2(e[e.size() - 2].first / e.back().first);
        else
          std::cout << "       ";
        std::cout << std::scientific << std::setprecision(3) << std::setw(15) << e.back().second;
        if (e.size() > 1 && which == Case::solid)
          std::cout << std::fixed << std::setprecision(2) << std::setw(7)
                    << std::log2(e[e.size() - 2].second / e.back().second);
        std::cout << std::defaultfloat << "\n";
      }
    const auto  &a = e[e.size() - 2], &b = e.back();
    const double order_v = std::log2(a.first / b.first);
    CHECK(std::abs(order_v - expected) < 0.2,
          std::string(name(which)) + ", " + scheme + ": order in time of v is " +
            std::to_string(expected).substr(0, 3) + " +- 0.2 (observed " + std::to_string(order_v) + ")");
    if (!fluid)
      {
        const double order_u = std::log2(a.second / b.second);
        CHECK(std::abs(order_u - expected) < 0.2,
              std::string(name(which)) + ", " + scheme + ": order in time of u is " + std::to_string(expected).substr(0, 3) +
                " +- 0.2 (observed " + std::to_string(order_u) + ")");
      }
    return e;
  }
} // namespace

int
main(int argc, char **argv)
{
  Utilities::MPI::MPI_InitFinalize mpi(argc, argv, 1);
  std::vector<std::pair<double, double>> galerkin; // the moving mesh's, Crank-Nicolson
  for (const Case which : {Case::solid, Case::fluid, Case::fluid_moving_mesh})
    {
      study(which, "backward Euler", 1.);
      const auto crank_nicolson = study(which, "Crank-Nicolson", 2.);
      if (which == Case::fluid_moving_mesh)
        galerkin = crank_nicolson;
      study(which, "shifted Crank-Nicolson", 2.);
    }
  // SUPG on the same moving mesh: its strong residual carries the weak form's theta
  // weights, so it adds no time error of its own. Its order alone cannot show that (tau
  // ~ dt/2 makes an O(dt) inconsistency O(dt^2)); its error against the Galerkin one can:
  // measured, within 0.3 % at every step, where the new level's residual alone gives 3.4-5x.
  const auto supg = study(Case::fluid_moving_mesh_supg, "Crank-Nicolson", 2.);
  for (unsigned int i = 0; i < supg.size(); ++i)
    CHECK(supg[i].first < 1.1 * galerkin[i].first,
          "fluid on a moving mesh, Crank-Nicolson: SUPG's error in v is within 10 % of the "
          "Galerkin form's at dt = 1/" + std::to_string(20u << i) + " s");
  return 0;
}
