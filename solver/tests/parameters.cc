// Strict parameter handling: every kind of bad input stops with a ParameterError naming the
// offending entry, before any mesh is read or anything assembled; a good file parses.
#include "common.h"

#include <aortic/tags.h>

#include <deal.II/grid/grid_generator.h>

using namespace dealii;

namespace
{
  const std::string good = R"(
subsection Fluid
  set Material ids = fluid
end
subsection Solid
  set Material ids = bar
end
subsection Boundary conditions
  set Constants = U=0.2, H=0.41
  set Velocity = inlet: 1.5*U*y*(H-y)/(H/2)^2, 0; channel_wall: 0, 0
  set Displacement = inlet: 0, 0
  set Do-nothing outflow = outlet
end
)";

  // Expect a ParameterError whose message contains @p needle.
  void
  expect_error(const std::string &text, const std::string &needle, const std::string &what)
  {
    try
      {
        parameters_from(text);
      }
    catch (const aortic::ParameterError &e)
      {
        const std::string msg = e.what();
        CHECK(msg.find(needle) != std::string::npos,
              what + " is rejected naming '" + needle + "' (message: " + msg + ")");
        return;
      }
    CHECK(false, what + " is rejected");
  }

  std::string
  with(const std::string &subsection, const std::string &line)
  {
    return good + "subsection " + subsection + "\n  " + line + "\nend\n";
  }
} // namespace

int
main(int argc, char **argv)
{
  Utilities::MPI::MPI_InitFinalize mpi(argc, argv, 1);
  const auto p = parameters_from(good);
  CHECK(p.bc.velocity.size() == 2 && p.bc.velocity[0].boundary_id == aortic::tags::boundary::inlet,
        "a good file parses, tag names become ids");
  CHECK(std::abs(p.solid.mu() - 0.5e6) < 1e-6 && std::abs(p.solid.lambda() - 2e6) < 1e-6,
        "default E = 1.4e6 Pa, nu = 0.4 give the Turek-Hron mu = 0.5e6 Pa, lambda = 2e6 Pa");
  CHECK(std::abs(p.time.theta_for(0.01) - 0.51) < 1e-14, "shifted CN: theta = 1/2 + dt");
  {
    const auto own = parameters_from(with("Solid", "set Young's modulus by material = bar: 7e5"));
    const auto bar = aortic::tags::material::bar, flap = aortic::tags::material::flap;
    CHECK(std::abs(own.solid.mu(bar) - 2.5e5) < 1e-6 &&
            std::abs(own.solid.lambda(bar) - 1e6) < 1e-6,
          "a material's own E = 7e5 Pa gives it mu = E/(2(1+nu)) = 2.5e5 Pa, lambda = 1e6 Pa");
    CHECK(std::abs(own.solid.mu(flap) - 0.5e6) < 1e-6 && std::abs(own.solid.mu() - 0.5e6) < 1e-6,
          "a material without one of its own keeps Young's modulus");
  }

  expect_error(with("Fluid", "set Viscosity = 1"), "Viscosity", "an unknown entry");
  expect_error(with("Fluid", "set Density = heavy"), "Density", "a non-numeric density");
  expect_error(with("Fluid", "set Density = -1"), "Fluid/Density", "a negative fluid density");
  expect_error(with("Fluid", "set Kinematic viscosity = 0"), "Fluid/Kinematic viscosity",
               "a zero viscosity");
  expect_error(with("Solid", "set Young's modulus = -5"), "Solid/Young's modulus",
               "a negative Young's modulus");
  const std::string by_material = "Solid/Young's modulus by material";
  expect_error(with("Solid", "set Young's modulus by material = fluid: 7e5"), by_material,
               "a modulus for a material that is not solid");
  expect_error(with("Solid", "set Young's modulus by material = bar: soft"), by_material,
               "a modulus that is not a number");
  expect_error(with("Solid", "set Young's modulus by material = bar: -7e5"), by_material,
               "a negative modulus of a material");
  expect_error(with("Solid", "set Young's modulus by material = bar 7e5"), by_material,
               "a modulus without its material");
  expect_error(with("Solid", "set Young's modulus by material = bar: 7e5; bar: 8e5"),
               by_material, "a material given twice");
  expect_error(with("Solid", "set Poisson's ratio = 0.5"), "Solid/Poisson's ratio",
               "nu_s = 0.5");
  expect_error(with("Solid", "set Density = -1000"), "Solid/Density", "a negative solid density");
  expect_error(with("Boundary conditions", "set Velocity = inlet: 1.5*U*y*(H-y, 0"),
               "Boundary conditions/Velocity", "an expression that does not parse");
  expect_error(with("Boundary conditions", "set Velocity = inlet: 0"),
               "Boundary conditions/Velocity", "an expression with too few components");
  expect_error(with("Boundary conditions", "set Displacement = aorta: 0, 0"),
               "Boundary conditions/Displacement", "an unknown boundary name");
  expect_error(with("Boundary conditions", "set Robin support = outer_top: -1, 0"),
               "Boundary conditions/Robin support", "a negative support stiffness");
  expect_error(with("Boundary conditions", "set Robin support = outer_top: 1"),
               "Boundary conditions/Robin support", "a support without its damping");
  expect_error(with("Boundary conditions", "set Robin support = outer_top: 0, 0"),
               "Boundary conditions/Robin support", "a support of nothing");
  expect_error(with("Boundary conditions", "set Robin support = inlet: 1, 0"),
               "Boundary conditions/Robin support",
               "a support where the displacement is prescribed");
  expect_error(with("Boundary conditions", "set Backflow stabilization = -1"),
               "Backflow stabilization", "a negative backflow beta");
  expect_error(with("Solid", "set Body force = 0, -g"), "Solid/Body force",
               "an undefined variable in the body force");
  expect_error(with("Time", "set Scheme = leapfrog"), "Scheme", "an unknown time scheme");
  expect_error(with("Mesh motion", "set Alpha_u = 0"), "Mesh motion/Alpha_u", "alpha_u = 0");
  // error-controlled steps
  const std::string adaptive = "set Steady = false\n  set Adaptive = true\n  ";
  expect_error(with("Time", "set Steady = true\n  set Adaptive = true"), "Time/Adaptive",
               "adaptive steps in a steady run");
  expect_error(with("Time", adaptive + "set Velocity tolerance = 0"), "Time/Velocity tolerance",
               "a zero velocity tolerance");
  expect_error(with("Time", adaptive + "set Displacement tolerance = -1e-6"),
               "Time/Displacement tolerance", "a negative displacement tolerance");
  expect_error(with("Time", adaptive + "set Safety factor = 1"), "Time/Safety factor",
               "a safety factor of 1");
  expect_error(with("Time", adaptive + "set Maximum step growth = 1"),
               "Time/Maximum step growth", "a step growth of 1");
  expect_error(with("Time", adaptive + "set Maximum time step = 1e-6"), "Time/Maximum time step",
               "a largest step below the smallest");
  expect_error(with("Time", adaptive + "set Minimum time step = 0.5"), "Time/Minimum time step",
               "a floor above the first step");
  // the estimate and the step law are a second-order step's
  expect_error(with("Time", adaptive + "set Scheme = backward Euler"), "Time/Scheme",
               "adaptive steps with backward Euler");
  expect_error(with("Time", adaptive + "set Scheme = theta\n  set Theta = 0.6"), "Time/Scheme",
               "adaptive steps with theta = 0.6");
  parameters_from(with("Time", adaptive + "set Scheme = theta\n  set Theta = 0.5"));
  parameters_from(with("Time", adaptive + "set Scheme = Crank-Nicolson"));
  // an outlet has one Windkessel: the residual would take one, the Jacobian both
  expect_error(with("Boundary conditions", "set Windkessel = outlet: 1, 1, 1, 0; outlet: 2, 1, 1, 0"),
               "Boundary conditions/Windkessel", "two Windkessels on one outlet");

  // Ids the mesh does not have are caught by setup(), before any assembly.
  {
    aortic::FSIProblem<2> problem(parameters_from(with("Output", "set Force boundaries = cylinder")));
    GridGenerator::hyper_cube(problem.get_triangulation(), 0, 1, true);
    for (const auto &cell : problem.get_triangulation().active_cell_iterators())
      {
        cell->set_material_id(aortic::tags::material::fluid);
        for (const auto &face : cell->face_iterators())
          if (face->at_boundary())
            face->set_boundary_id(face->boundary_id() == 0 ? aortic::tags::boundary::inlet :
                                  face->boundary_id() == 1 ? aortic::tags::boundary::outlet :
                                                             aortic::tags::boundary::channel_wall);
      }
    bool caught = false;
    try
      {
        problem.setup();
      }
    catch (const aortic::ParameterError &e)
      {
        caught = std::string(e.what()).find("Output/Force boundaries") != std::string::npos;
        std::cout << "  (" << e.what() << ")" << std::endl;
      }
    CHECK(caught, "a boundary the mesh does not have is rejected naming the entry");
  }
  {
    aortic::FSIProblem<2> problem(parameters_from(good));
    GridGenerator::hyper_cube(problem.get_triangulation(), 0, 1, false);
    for (const auto &cell : problem.get_triangulation().active_cell_iterators())
      cell->set_material_id(aortic::tags::material::outer_wall);
    bool caught = false;
    try
      {
        problem.setup();
      }
    catch (const aortic::ParameterError &e)
      {
        caught = std::string(e.what()).find("outer_wall") != std::string::npos;
      }
    CHECK(caught, "a material that neither fluid nor solid lists is rejected naming it");
  }
  return 0;
}
