// The FSI solver program: reads a parameter file (.prm or .json), the mesh it names, and
// runs the steady or transient monolithic ALE FSI problem.
//
//   aortic_solver case.prm [--restart] [--set "Subsection/Entry=value" ...]   run
//   aortic_solver --print-parameters [prm|json]   every entry with its default and
//                                                 documentation (json: also its pattern)
//   aortic_solver --version                       "aortic_solver <version>" (pyproject.toml's)
//
// A run's first line of output and the first line of used_parameters.prm say the version.
// The build writes the JSON listing to build/solver/parameters.json, so that the workflow
// and the manual can read the defaults and limits without running the program.
//
// --restart continues from the checkpoint in the output directory (Output/Checkpoint
// interval) when it was written with the same parameters, exactly as if never interrupted;
// Time/End time may differ, so a finished run can be extended, and so may the Newton and
// Linear solver entries, so a run whose Newton failed can go on with other settings
// (aortic::restart_fingerprint).
//
// Exit codes: 0 success, 1 bad input (parameters, mesh), 2 Newton did not converge,
// 3 mesh inversion (det F <= 0), 4 other error, 5 a state that is not finite (NaN or
// infinite residual, update or state), 6 stopped by SIGTERM or SIGINT after finishing the
// step under way and writing its checkpoint (run again with --restart to go on; a second
// signal ends the run at once).
//
// mpirun -np N aortic_solver case.prm runs the problem distributed over N processes (see
// FSIProblem::setup); the first one prints and writes the files, and every error is met by
// all processes alike (the state is the same on all), so all leave with the same code.
#include <aortic/fsi.h>
#include <aortic/mesh.h>
#include <aortic/version.h>

#include <deal.II/base/mpi.h>

#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

namespace
{
  template <int dim>
  void
  run(const aortic::parameters::All &prm, const std::string &fingerprint, const bool restart)
  {
    aortic::FSIProblem<dim> problem(prm);
    try
      {
        problem.parameter_fingerprint = fingerprint;
        problem.restart               = restart;
        problem.read_mesh();
        problem.setup();
        problem.run();
        problem.get_timer().print_summary();
        problem.write_timing();
      }
    catch (const std::exception &e)
      {
        // Bad input, Newton's failure and an inverted mesh are met by all processes alike;
        // anything else may have stopped this one alone, while the others wait for it in a
        // collective call: say what, and end them all.
        const bool met_by_all = dynamic_cast<const aortic::ParameterError *>(&e) ||
                                dynamic_cast<const aortic::MeshError *>(&e) ||
                                dynamic_cast<const aortic::NewtonFailure *>(&e) ||
                                dynamic_cast<const aortic::RunInterrupted *>(&e) ||
                                dynamic_cast<const aortic::MeshInversion *>(&e);
        if (problem.n_processes() > 1 && !met_by_all)
          {
            std::cerr << "Error on MPI process "
                      << dealii::Utilities::MPI::this_mpi_process(MPI_COMM_WORLD) << ": "
                      << e.what() << std::endl;
            MPI_Abort(MPI_COMM_WORLD, 4);
          }
        throw;
      }
  }
} // namespace

int
main(int argc, char **argv)
{
  dealii::Utilities::MPI::MPI_InitFinalize mpi(argc, argv, 1);
  // Only the first process speaks: the others' messages would repeat its own. Their errors
  // of the kinds all processes meet alike (bad input, Newton, inversion) are its errors too;
  // any other is said by the process that met it.
  const unsigned int rank          = dealii::Utilities::MPI::this_mpi_process(MPI_COMM_WORLD);
  const bool         first_process = rank == 0;
  std::ofstream      silent;
  std::ostream       shared_errors(first_process ? std::cerr.rdbuf() : silent.rdbuf());
  if (!first_process)
    std::cout.rdbuf(silent.rdbuf());
  const std::string other_error = first_process ? "Error: " : "Error on MPI process " + std::to_string(rank) + ": ";
  const std::string        arg = argc > 1 ? argv[1] : "";
  const std::string        name_and_version = std::string("aortic_solver ") + aortic::version;
  std::vector<std::string> overrides;
  bool                     restart = false, usage_error = argc < 2;
  // --print-parameters takes one optional word, --version none; a run takes options.
  const bool print_parameters = arg == "--print-parameters";
  const std::string listing = print_parameters && argc > 2 ? argv[2] : "prm";
  if (print_parameters)
    usage_error = argc > 3 || (listing != "prm" && listing != "json");
  else if (arg == "--version")
    usage_error = argc > 2;
  else
    for (int i = 2; i < argc; ++i)
      if (std::string(argv[i]) == "--restart")
        restart = true;
      else if (std::string(argv[i]) == "--set" && i + 1 < argc)
        overrides.emplace_back(argv[++i]);
      else
        usage_error = true;
  if (usage_error)
    {
      std::cerr << "usage: " << argv[0]
                << " parameters.prm|parameters.json [--restart] [--set \"Subsection/Entry=value\" ...]\n"
                << "       " << argv[0] << " --print-parameters [prm|json]\n"
                << "       " << argv[0] << " --version" << std::endl;
      return 1;
    }
  try
    {
      if (arg == "--version")
        {
          std::cout << name_and_version << std::endl;
          return 0;
        }
      if (print_parameters)
        {
          dealii::ParameterHandler prm;
          aortic::parameters::All::declare_parameters(prm);
          // JSON: per entry value, default_value, documentation, pattern (an index) and
          // pattern_description, the limits a program reading it can check against.
          prm.print_parameters(std::cout, listing == "json" ? dealii::ParameterHandler::JSON :
                                                              dealii::ParameterHandler::PRM);
          return 0;
        }
      // The first line of a run's output, so that a log says which solver wrote it.
      std::cout << name_and_version << std::endl;
      // The mesh's dimension first; then the whole file is parsed for it.
      const std::string mesh_file = aortic::read_mesh_file_entry(arg, overrides);
      if (mesh_file.empty())
        throw aortic::ParameterError("Mesh/File", "no mesh file given");
      const int dim = aortic::mesh_dimension(mesh_file);
      dealii::ParameterHandler prm_handler;
      const auto prm = aortic::read_parameters(arg, dim, prm_handler, overrides);
      std::filesystem::create_directories(prm.output.directory);
      if (first_process)
        {
          std::ofstream out(std::filesystem::path(prm.output.directory) / "used_parameters.prm");
          // A comment, which deal.II's parser and postprocess/'s reader skip like the
          // listing's own header below it.
          out << "# " << name_and_version << "\n";
          prm_handler.print_parameters(out, dealii::ParameterHandler::PRM);
        }
      if (dim == 2)
        run<2>(prm, aortic::restart_fingerprint(prm_handler), restart);
      else
        run<3>(prm, aortic::restart_fingerprint(prm_handler), restart);
    }
  catch (const aortic::ParameterError &e)
    {
      shared_errors << "Error: " << e.what() << std::endl;
      return 1;
    }
  catch (const aortic::MeshError &e)
    {
      shared_errors << "Error: mesh file: " << e.what() << std::endl;
      return 1;
    }
  catch (const aortic::NonFiniteState &e)
    {
      shared_errors << "Error: " << e.what() << std::endl;
      return 5;
    }
  catch (const aortic::RunInterrupted &e)
    {
      shared_errors << "Error: " << e.what() << std::endl;
      return 6;
    }
  catch (const aortic::NewtonFailure &e)
    {
      shared_errors << "Error: " << e.what() << std::endl;
      return 2;
    }
  catch (const aortic::MeshInversion &e)
    {
      shared_errors << "Error: mesh inversion: " << e.what() << std::endl;
      return 3;
    }
  catch (const dealii::ExceptionBase &e)
    {
      std::cerr << other_error << e.what() << std::endl;
      return 4;
    }
  catch (const std::exception &e)
    {
      std::cerr << other_error << e.what() << std::endl;
      return 4;
    }
  return 0;
}
