// The FSI solver program: reads a parameter file (.prm or .json), the mesh it names, and
// runs the steady or transient monolithic ALE FSI problem.
//
//   aortic_solver case.prm [--set "Subsection/Entry=value" ...]   run
//   aortic_solver --print-parameters    print every entry with its default and documentation
//
// Exit codes: 0 success, 1 bad input (parameters, mesh), 2 Newton did not converge,
// 3 mesh inversion (det F <= 0), 4 other error.
#include <aortic/fsi.h>
#include <aortic/mesh.h>

#include <deal.II/base/mpi.h>

#include <filesystem>
#include <fstream>
#include <iostream>
#include <string>
#include <vector>

namespace
{
  template <int dim>
  void
  run(const aortic::parameters::All &prm)
  {
    aortic::FSIProblem<dim> problem(prm);
    problem.read_mesh();
    problem.setup();
    problem.run();
    problem.timer.print_summary();
  }
} // namespace

int
main(int argc, char **argv)
{
  dealii::Utilities::MPI::MPI_InitFinalize mpi(argc, argv, 1);
  std::vector<std::string> overrides;
  for (int i = 2; i + 1 < argc; i += 2)
    if (std::string(argv[i]) == "--set")
      overrides.emplace_back(argv[i + 1]);
  if (argc < 2 || argc % 2 != 0 || overrides.size() != static_cast<unsigned>(argc - 2) / 2)
    {
      std::cerr << "usage: " << argv[0]
                << " parameters.prm|parameters.json [--set \"Subsection/Entry=value\" ...]\n"
                << "       " << argv[0] << " --print-parameters" << std::endl;
      return 1;
    }
  const std::string arg = argv[1];
  try
    {
      if (arg == "--print-parameters")
        {
          dealii::ParameterHandler prm;
          aortic::parameters::All::declare_parameters(prm);
          prm.print_parameters(std::cout, dealii::ParameterHandler::PRM);
          return 0;
        }
      // A first pass only to find the mesh and its dimension; the second pass parses for it.
      int dim = 2;
      {
        dealii::ParameterHandler probe;
        const auto p0 = aortic::read_parameters(arg, 2, probe, overrides);
        if (p0.mesh.file.empty())
          throw aortic::ParameterError("Mesh/File", "no mesh file given");
        dim = aortic::mesh_dimension(p0.mesh.file);
      }
      dealii::ParameterHandler prm_handler;
      const auto prm = aortic::read_parameters(arg, dim, prm_handler, overrides);
      std::filesystem::create_directories(prm.output.directory);
      {
        std::ofstream out(std::filesystem::path(prm.output.directory) / "used_parameters.prm");
        prm_handler.print_parameters(out, dealii::ParameterHandler::PRM);
      }
      if (dim == 2)
        run<2>(prm);
      else
        run<3>(prm);
    }
  catch (const aortic::ParameterError &e)
    {
      std::cerr << "Error: " << e.what() << std::endl;
      return 1;
    }
  catch (const aortic::NewtonFailure &e)
    {
      std::cerr << "Error: " << e.what() << std::endl;
      return 2;
    }
  catch (const aortic::MeshInversion &e)
    {
      std::cerr << "Error: mesh inversion: " << e.what() << std::endl;
      return 3;
    }
  catch (const dealii::ExceptionBase &e)
    {
      std::cerr << "Error: " << e.what() << std::endl;
      return 4;
    }
  catch (const std::exception &e)
    {
      std::cerr << "Error: " << e.what() << std::endl;
      return 4;
    }
  return 0;
}
