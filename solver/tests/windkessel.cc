// The three-element Windkessel outlet (Boundary conditions/Windkessel) against its exact
// solution: a rigid channel of fluid, driven at its inlet by the flux Q(t) = Q0 sin(w t),
// drains through an RCR outlet. The discrete flow is divergence-free cell by cell (the
// pressure space holds the constants), so the outlet passes exactly the inlet's flux, and
// the outlet pressure must be that of the ODE
//   p_out = P_c + R_p Q,   C dP_c/dt = Q - (P_c - P_ref) / R_d,   P_c(0) = P_0,
// whose solution, with tau = R_d C, is
//   P_c(t) = P_ref + R_d Q0 (sin w t - w tau cos w t) / (1 + (w tau)^2)
//            + (P_0 - P_ref + R_d Q0 w tau / (1 + (w tau)^2)) exp(-t / tau).
// Checked, with Crank-Nicolson and 100 steps a period (w dt = 0.063):
// - the flux out equals the flux in (to the solver's tolerance, 1e-9 of Q0);
// - the outlet pressure the solver applies follows the exact p_out (transient included):
//   Crank-Nicolson's error of a sinusoid is (w dt)^2 / 12 = 3.3e-4 of its amplitude, and
//   the error must lie within [0.5, 1.5] times that (measured: 2.96e-4);
// - the fluid's own pressure at the outlet's centre is that pressure: it differs from
//   p_out by the viscous normal stress rho nu dv_x/dx there, which vanishes for the
//   parabolic profile a straight rigid channel keeps (measured: 7e-8 of the amplitude;
//   checked to 1e-6);
// - amplitude and phase over the third period, from the projections onto sin and cos,
//   within 1e-3 relative and 1e-3 rad of the exact ones (p_out lags Q by 45 degrees here);
// - a run with backward Euler is first order: its error is of the order of w dt / 2 =
//   3.1e-2 of the amplitude (measured: 2.2e-2; checked in [0.3, 1.5] times that), so the
//   test sees a theta in the ODE other than the one of the rest of the weak form.
// - the energy terms (FSIProblem::compute_energy) close the balance over the run: the
//   work put in at the inlet equals the work out through the outlet, the viscous
//   dissipation and the kinetic energy gained, within 1e-3 of the work put in (the
//   trapezoidal rule over the steps, the pressure's and velocity gradient's traces at the
//   boundaries; measured: 5.5e-4); the work out is that done on the Windkessel, p_out Q,
//   within 1 % (the rest is the kinetic energy carried out and the viscous traction).
// Bad entries (a Windkessel on a boundary that is not an outlet, C <= 0) are refused.
#include "common.h"

#include <aortic/parameters.h>
#include <aortic/tags.h>

#include <deal.II/grid/grid_generator.h>
#include <deal.II/numerics/vector_tools.h>

#include <cmath>
#include <iomanip>

using namespace dealii;

namespace
{
  // the channel [0, L] x [0, H] m, the fluid and the RCR bed
  constexpr double L = 0.2, H = 0.1, rho = 1000., nu = 0.05, V = 0.1; // m, kg/m^3, m^2/s, m/s
  constexpr double R_p = 1e5, C = 2e-7, R_d = 1e6;  // Pa s/m^2, m^2/Pa, Pa s/m^2
  constexpr double P_ref = 1000., P_0 = 1000.;      // Pa
  constexpr double period = 1., omega = 2 * M_PI / period; // s, rad/s
  constexpr double Q0 = 2. / 3. * V * H;            // m^2/s, the parabola's flux

  double
  exact_outlet_pressure(const double t)
  {
    const double tau = R_d * C, wt = omega * tau, d = 1 + wt * wt;
    const double P_c = P_ref + R_d * Q0 * (std::sin(omega * t) - wt * std::cos(omega * t)) / d +
                       (P_0 - P_ref + R_d * Q0 * wt / d) * std::exp(-t / tau);
    return P_c + R_p * Q0 * std::sin(omega * t);
  }

  std::string
  parameters_text(const std::string &scheme, const std::string &windkessel)
  {
    std::ostringstream text;
    text << std::setprecision(17) << R"(
subsection Fluid
  set Density = )" << rho << R"(
  set Kinematic viscosity = )" << nu << R"(
  set Material ids = fluid
end
subsection Boundary conditions
  set Constants = V=)" << V << ", H=" << H << ", w=" << omega << R"(
  set Velocity = inlet: 4*V*y*(H-y)/H^2*sin(w*t), 0; channel_wall: 0, 0
  set Displacement = inlet: 0, 0; channel_wall: 0, 0; outlet: 0, 0
  set Do-nothing outflow = outlet
  set Windkessel = )" << windkessel << R"(
end
subsection Output
  set Verbose = false
  set Write snapshots = false
end
subsection Newton
  set Relative tolerance = 1e-12
  set Absolute tolerance = 1e-12
end
subsection Time
  set Steady = false
  set Scheme = )" << scheme << R"(
end
)";
    return text.str();
  }

  struct Result
  {
    double flux_mismatch;  // max |Q_out - Q_in| / Q0
    double applied_error;  // max |p_out - exact| / amplitude
    double fluid_error;    // max |p(L, H/2) - p_out| / amplitude
    double amplitude, phase; // Pa, rad, of p_out - P_ref over the third period
    double energy_residual;  // the energy balance's residual over the run / the inlet's work
    double outlet_share;     // the outlets' work / the work done on the Windkessel, 1
  };

  Result
  run(const std::string &scheme)
  {
    std::ostringstream rcr;
    rcr << std::setprecision(17) << "outlet: " << R_p << ", " << C << ", " << R_d << ", "
        << P_ref << ", " << P_0;
    aortic::FSIProblem<2> problem(parameters_from(parameters_text(scheme, rcr.str())));
    GridGenerator::subdivided_hyper_rectangle(problem.get_triangulation(), {4, 2},
                                              Point<2>(0, 0), Point<2>(L, H), true);
    label_box(problem.get_triangulation(),
              [](const Point<2> &) { return aortic::tags::material::fluid; });
    problem.setup();
    const double theta = scheme == "Crank-Nicolson" ? 0.5 : 1.;
    const unsigned int steps_per_period = 100;
    const double       dt                = period / steps_per_period;
    const double       tau = R_d * C, wt = omega * tau;
    const double amplitude = Q0 * std::hypot(R_p + R_d / (1 + wt * wt), R_d * wt / (1 + wt * wt));
    Result       r{0, 0, 0, 0, 0, 0, 0};
    double       s_sum = 0, c_sum = 0;
    double       t     = 0;
    // the energy balance by the trapezoidal rule: work in, work out, dissipated, and the
    // work done on the Windkessel, p_out Q (all J/m), from rest
    aortic::EnergyTerms before;
    double              w_in = 0, w_out = 0, dissipated = 0, on_windkessel = 0, pq_before = 0;
    for (unsigned int step = 1; step <= 3 * steps_per_period; ++step)
      {
        problem.do_time_step(t, t + dt, theta);
        t += dt;
        const auto   outlet = problem.outlet_states().at(0);
        const aortic::EnergyTerms e = problem.compute_energy(problem.get_solution());
        w_in += 0.5 * dt * (e.inlet_power + before.inlet_power);
        w_out += 0.5 * dt * (e.outlet_power + before.outlet_power);
        dissipated += 0.5 * dt * (e.dissipation + before.dissipation);
        on_windkessel += 0.5 * dt * (outlet.pressure * outlet.flow_rate + pq_before);
        before    = e;
        pq_before = outlet.pressure * outlet.flow_rate;
        const double q_in   = Q0 * std::sin(omega * t);
        r.flux_mismatch     = std::max(r.flux_mismatch, std::abs(outlet.flow_rate - q_in) / Q0);
        const double exact  = exact_outlet_pressure(t);
        r.applied_error = std::max(r.applied_error, std::abs(outlet.pressure - exact) / amplitude);
        Vector<double> value(5);
        VectorTools::point_value(problem.get_mapping(), problem.get_dof_handler(),
                                 problem.get_solution(), Point<2>(L * (1 - 1e-9), H / 2), value);
        r.fluid_error = std::max(r.fluid_error, std::abs(value[4] - outlet.pressure) / amplitude);
        if (step > 2 * steps_per_period) // the third period: the rectangle rule is exact
          {
            s_sum += (outlet.pressure - P_ref) * std::sin(omega * t);
            c_sum += (outlet.pressure - P_ref) * std::cos(omega * t);
          }
      }
    r.energy_residual = (w_in + w_out - dissipated - before.kinetic - before.elastic) / w_in;
    r.outlet_share    = -w_out / on_windkessel;
    std::cout << scheme << ": energy over the run: in " << w_in << " J/m, out " << -w_out
              << " J/m (on the Windkessel " << on_windkessel << "), dissipated " << dissipated
              << ", kinetic energy at the end " << before.kinetic << "; residual "
              << r.energy_residual << " of the work in" << std::endl;
    // p - P_ref = a sin + b cos (+ the transient, exp(-2 s / 0.2 s) = 5e-5 of it)
    const double a = 2 * s_sum / steps_per_period, b = 2 * c_sum / steps_per_period;
    r.amplitude    = std::hypot(a, b);
    r.phase        = std::atan2(b, a);
    std::cout << scheme << ": flux mismatch " << r.flux_mismatch << ", applied p_out error "
              << r.applied_error << ", fluid pressure - p_out " << r.fluid_error
              << " (of the amplitude " << amplitude << " Pa); third period amplitude "
              << r.amplitude << " Pa, phase " << r.phase << " rad" << std::endl;
    return r;
  }

  // The refusal of a bad entry, as its message (empty: accepted).
  std::string
  refusal(const std::string &windkessel, const bool with_outlet)
  {
    try
      {
        std::string text = parameters_text("Crank-Nicolson", windkessel);
        if (!with_outlet)
          text.replace(text.find("set Do-nothing outflow = outlet"),
                       std::string("set Do-nothing outflow = outlet").size(), "");
        parameters_from(text);
      }
    catch (const aortic::ParameterError &e)
      {
        return e.what();
      }
    return "";
  }
} // namespace

int
main(int argc, char **argv)
{
  Utilities::MPI::MPI_InitFinalize mpi(argc, argv, 1);
  const double tau = R_d * C, wt = omega * tau, d = 1 + wt * wt;
  const double a = R_p + R_d / d, b = -R_d * wt / d;
  const double amplitude = Q0 * std::hypot(a, b), phase = std::atan2(b, a);

  const double w_dt = omega * period / 100;
  const Result cn   = run("Crank-Nicolson");
  CHECK(cn.flux_mismatch < 1e-9, "the outlet passes the inlet's flux");
  CHECK(cn.applied_error > 0.5 * w_dt * w_dt / 12 && cn.applied_error < 1.5 * w_dt * w_dt / 12,
        "the applied outlet pressure follows the exact RCR pressure to Crank-Nicolson's error");
  CHECK(cn.fluid_error < 1e-6, "the fluid's pressure at the outlet is the applied one");
  CHECK(std::abs(cn.amplitude / amplitude - 1) < 1e-3, "the amplitude is the RCR model's");
  CHECK(std::abs(cn.phase - phase) < 1e-3, "the phase is the RCR model's");
  CHECK(std::abs(cn.energy_residual) < 1e-3,
        "the energy balance closes: work in = work out + dissipated + kinetic energy");
  CHECK(std::abs(cn.outlet_share - 1) < 1e-2,
        "the work through the outlet is the work done on the Windkessel");
  const Result be = run("backward Euler");
  CHECK(be.applied_error > 0.3 * w_dt / 2 && be.applied_error < 1.5 * w_dt / 2,
        "backward Euler's error is first order");

  const std::string not_outlet = refusal("outlet: 1, 1, 1, 0", false);
  CHECK(not_outlet.find("Boundary conditions/Windkessel") != std::string::npos &&
          not_outlet.find("not an outlet") != std::string::npos,
        "a Windkessel on a boundary that is not an outlet is refused: " + not_outlet);
  const std::string no_compliance = refusal("outlet: 1, 0, 1, 0", true);
  CHECK(no_compliance.find("compliance C must be > 0") != std::string::npos,
        "a compliance of 0 is refused: " + no_compliance);
  const std::string negative = refusal("outlet: -1, 1, 1, 0", true);
  CHECK(negative.find("R_p must be >= 0") != std::string::npos,
        "a negative resistance is refused: " + negative);
  return 0;
}
