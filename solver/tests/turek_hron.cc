// Turek & Hron (2006) steady benchmarks on the coarsest mesh of meshing/ (level 0, 912
// cells, 17,984 DoFs), against the published values in turek_hron_2006.json, and the first
// time step of the transient ones against what that step must give.
//
//   test_turek_hron CASE case.prm mesh.msh turek_hron_2006.json targets.json
//   test_turek_hron CASE case.prm mesh.msh turek_hron_2006.json targets.json --first-step
//
// Steady cases:
// Tolerances (relative to the reference): measured level-0 discretisation errors are
// CFD1 drag +0.14 %, lift +0.26 %; CSM1 ux +0.27 %, uy +0.16 %; CSM2 ux +0.28 %, uy +0.14 %
// (13 Newton iterations, with the natural monotonicity test of its .prm); CFD2 drag -0.21 %,
// lift +3.2 % (+0.03 / +0.75 % on level 1); FSI1 ux +0.66 %,
// uy +1.23 %, drag +0.11 %, lift +0.22 %, and all of them shrink on level 1 (CFD1 +0.07 /
// +0.14 %, FSI1 +0.19 / +0.54 / +0.05 / +0.18 %), so they are discretisation errors. The
// tolerances, about 1.5 times these, per case and quantity, are targets.json's level_0 (one
// place for the benchmark's claims). A wrong term is far outside: dropping the do-nothing
// correction or the ALE terms moves drag/lift by percents, a wrong traction sign or a
// missing solid term by 100 %.
//
// First step (--first-step, Delta t = 1e-3 s from rest), where the published values are of a
// periodic state that the step does not reach, checks what the step itself must satisfy:
//  - CSM3: the bar starts falling under gravity g = 2 m/s^2. Point A, 0.35 m from the clamp,
//    falls freely for a while: an elastic wave (c = sqrt(E/rho_s) = 37 m/s) needs 9 ms to
//    come from the clamp, and in the implicit step the clamp's influence decays over
//    c Delta t = 3.7 cm. The theta-scheme integrates constant acceleration as
//    u = theta g Delta t^2, which is the exact g Delta t^2 / 2 for its Crank-Nicolson.
//    Checked to 0.1 %; ux_A must stay below 0.1 % of uy_A.
//  - CFD3, FSI2, FSI3: mass conservation. The inflow's flux is U_mean H times the ramp
//    (1 - cos(pi t/2))/2 (the parabola integrates to U_mean H; Q2 interpolates it exactly),
//    and the discontinuous P1 pressure tests div(J F^-1 v) = 0 with the constant on each
//    cell, so the flux of v through the fluid region's whole boundary in the current
//    configuration (inlet, outlet and wetted structure; cof(F) N dA = n da is continuous
//    across faces) vanishes to the solver's tolerance. A wrong inflow or a lost pressure
//    constraint fails the first, a wrong divergence term the second.#include <aortic/fsi.h>
#include <aortic/tags.h>

#include <boost/property_tree/json_parser.hpp>
#include <boost/property_tree/ptree.hpp>

#include <deal.II/base/quadrature_lib.h>
#include <deal.II/fe/fe_values.h>
#include <deal.II/physics/elasticity/kinematics.h>

#include <chrono>
#include <cmath>
#include <iomanip>

// Last: deal.II's physics headers undefine a CHECK macro defined before them.
#include "common.h"

using namespace dealii;

namespace
{
  /** Flux [m^2/s] of v through the faces of fluid cells that lie on the domain boundary with
   *  @p boundary_id (any id: numbers::invalid_boundary_id) or, with @p interfaces, face a
   *  cell that is not fluid, in the current configuration: the sum of v . cof(F) N dA. */
  double
  fluid_flux(const aortic::FSIProblem<2> &problem, const types::boundary_id boundary_id,
             const bool interfaces)
  {
    const QGauss<1>          quad(problem.get_fe().degree + 1);
    FEFaceValues<2>          fv(problem.get_mapping(), problem.get_fe(), quad,
                       update_values | update_gradients | update_normal_vectors |
                         update_JxW_values);
    const FEValuesExtractors::Vector v(0), u(2);
    std::vector<Tensor<1, 2>>        vq(quad.size());
    std::vector<Tensor<2, 2>>        grad_u(quad.size());
    double                           flux = 0.;
    for (const auto &cell : problem.get_dof_handler().active_cell_iterators())
      if (problem.get_cell_states().is_fluid(cell->active_cell_index()))
        for (const unsigned int f : cell->face_indices())
          {
            const bool boundary = cell->at_boundary(f);
            const bool wanted =
              boundary ? (boundary_id == numbers::invalid_boundary_id ||
                          cell->face(f)->boundary_id() == boundary_id) :
                         interfaces && !problem.get_cell_states().is_fluid(cell->neighbor(f)->active_cell_index());
            if (!wanted)
              continue;
            fv.reinit(cell, f);
            fv[v].get_function_values(problem.get_solution(), vq);
            fv[u].get_function_gradients(problem.get_solution(), grad_u);
            for (unsigned int q = 0; q < quad.size(); ++q)
              {
                const Tensor<2, 2> F = Physics::Elasticity::Kinematics::F(grad_u[q]);
                flux += vq[q] * (determinant(F) * transpose(invert(F)) * fv.normal_vector(q)) *
                        fv.JxW(q);
              }
          }
    return flux;
  }

  int
  first_step(const std::string &name, const aortic::parameters::All &prm,
             aortic::FSIProblem<2> &problem)
  {
    const double dt = prm.time.time_step;
    problem.run();
    const auto f = problem.compute_functionals(problem.get_solution());
    std::cout << name << ": one step of " << dt << " s, " << problem.n_dofs() << " DoFs\n";
    if (name == "CSM3")
      {
        const double theta = prm.time.theta_for(dt);
        const double g     = std::stod(prm.solid.body_force.at(1)); // m/s^2
        const double exact = theta * g * dt * dt;     // m
        const Tensor<1, 2> uA = f.probe_displacement.at(0);
        std::cout << "  uy_A = " << uA[1] << " m, theta g dt^2 = " << exact << " m, ux_A = "
                  << uA[0] << " m\n";
        CHECK(std::abs(uA[1] - exact) <= 1e-3 * std::abs(exact),
              "CSM3: point A falls theta g dt^2 in the first step (0.1 %)");
        CHECK(std::abs(uA[0]) <= 1e-3 * std::abs(exact), "CSM3: and does not move sideways");
        return 0;
      }
    const double U = prm.bc.constants.at("U"), H = prm.bc.constants.at("H"); // m/s, m
    const double ramp = 0.5 * (1. - std::cos(M_PI * dt / 2.));
    const double q_in = -fluid_flux(problem, aortic::tags::boundary::inlet, false); // m^2/s
    const double net  = fluid_flux(problem, numbers::invalid_boundary_id, true);
    std::cout << "  inflow " << q_in << " m^2/s (U H ramp = " << U * H * ramp
              << "), net flux out of the fluid " << net << " m^2/s\n";
    CHECK(std::abs(q_in - U * H * ramp) <= 1e-9 * U * H * ramp,
          name + ": the inflow's flux is U_mean H times the ramp");
    CHECK(std::abs(net) <= 1e-8 * q_in, name + ": the fluid conserves mass (1e-8 of the inflow)");
    return 0;
  }
} // namespace

int
main(int argc, char **argv)
{
  Utilities::MPI::MPI_InitFinalize mpi(argc, argv, 1);
  const bool one_step = argc == 7 && std::string(argv[6]) == "--first-step";
  if (argc != 6 && !one_step)
    {
      std::cerr << "usage: test_turek_hron CASE case.prm mesh.msh turek_hron_2006.json targets.json"
                   " [--first-step]" << std::endl;
      return 2;
    }
  const std::string name = argv[1];
  boost::property_tree::ptree ref;
  boost::property_tree::read_json(argv[4], ref);
  const auto &r = ref.get_child("reference").get_child(name);

  const auto start = std::chrono::steady_clock::now();
  ParameterHandler prm_handler;
  std::vector<std::string> overrides = {std::string("Mesh/File=") + argv[3],
                                        "Output/Directory=turek_hron_" + name,
                                        "Output/Write snapshots=false", "Output/Verbose=false"};
  if (one_step)
    overrides.insert(overrides.end(), {"Time/Time step=1e-3", "Time/End time=1e-3",
                                       "Output/Directory=turek_hron_" + name + "_first_step"});
  const auto prm = aortic::read_parameters(argv[2], 2, prm_handler, overrides);
  aortic::FSIProblem<2> problem(prm);
  problem.read_mesh();
  problem.setup();
  if (one_step)
    return first_step(name, prm, problem);
  const auto info = problem.solve_steady();
  const auto f    = problem.compute_functionals(problem.get_solution());
  const double wall =
    std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::cout << name << ": " << problem.n_dofs() << " DoFs, " << info.load_steps
            << " load step(s), " << info.iterations << " Newton iterations, " << wall
            << " s wall\n";

  struct Quantity
  {
    std::string key;
    double      value, tolerance;
  };
  std::vector<Quantity> checks;
  // Displacements are reported in mm, forces in N/m.
  // The tolerances: targets.json's level_0 (beside the reference values), one per quantity.
  boost::property_tree::ptree targets;
  boost::property_tree::read_json(argv[5], targets);
  const auto tolerance = [&](const std::string &key) {
    return targets.get_child("level_0").get_child(name).get<double>(key);
  };
  if (r.count("ux_A"))
    checks.push_back({"ux_A", 1e3 * f.probe_displacement.at(0)[0], tolerance("ux_A")});
  if (r.count("uy_A"))
    checks.push_back({"uy_A", 1e3 * f.probe_displacement.at(0)[1], tolerance("uy_A")});
  if (r.count("drag"))
    checks.push_back({"drag", f.force[0], tolerance("drag")});
  if (r.count("lift"))
    checks.push_back({"lift", f.force[1], tolerance("lift")});
  for (const auto &q : checks)
    {
      const double reference = r.get<double>(q.key);
      const double rel       = (q.value - reference) / std::abs(reference);
      std::cout << "  " << std::setw(5) << q.key << " = " << std::setw(12) << q.value
                << "  reference " << std::setw(10) << reference << "  rel. error "
                << std::showpos << 100 * rel << std::noshowpos << " %" << std::endl;
      CHECK(std::abs(rel) <= q.tolerance, name + " " + q.key + " within " +
                                            std::to_string(100 * q.tolerance) + " % of Turek-Hron");
    }
  CHECK(!checks.empty(), name + " has reference values to compare with");
  return 0;
}
