// Turek & Hron (2006) steady benchmarks on the coarsest mesh of meshing/ (level 0, 912
// cells, 17,984 DoFs), against the published values in turek_hron_2006.json.
//
//   test_turek_hron CASE case.prm mesh.msh turek_hron_2006.json
//
// Tolerances (relative to the reference): measured level-0 discretisation errors are
// CFD1 drag +0.14 %, lift +0.26 %; CSM1 ux +0.27 %, uy +0.16 %; CSM2 ux +0.28 %, uy +0.14 %
// (13 Newton iterations, with the natural monotonicity test of its .prm); FSI1 ux +0.66 %,
// uy +1.23 %, drag +0.11 %, lift +0.22 %, and all of them shrink on level 1 (CFD1 +0.07 /
// +0.14 %, FSI1 +0.19 / +0.54 / +0.05 / +0.18 %), so they are discretisation errors. The
// tolerances allow about twice that: drag 0.3 %, lift 1 %, displacement 2 %. A wrong term is far outside:
// dropping the do-nothing correction or the ALE terms moves drag/lift by percents, a wrong
// traction sign or a missing solid term by 100 %.
#include "common.h"

#include <aortic/fsi.h>

#include <boost/property_tree/json_parser.hpp>
#include <boost/property_tree/ptree.hpp>

#include <chrono>
#include <iomanip>

using namespace dealii;

int
main(int argc, char **argv)
{
  Utilities::MPI::MPI_InitFinalize mpi(argc, argv, 1);
  if (argc != 5)
    {
      std::cerr << "usage: test_turek_hron CASE case.prm mesh.msh turek_hron_2006.json" << std::endl;
      return 2;
    }
  const std::string name = argv[1];
  boost::property_tree::ptree ref;
  boost::property_tree::read_json(argv[4], ref);
  const auto &r = ref.get_child("reference").get_child(name);

  const auto start = std::chrono::steady_clock::now();
  ParameterHandler prm_handler;
  const auto prm = aortic::read_parameters(argv[2], 2, prm_handler,
                                           {std::string("Mesh/File=") + argv[3],
                                            "Output/Directory=turek_hron_" + name,
                                            "Output/Write snapshots=false",
                                            "Output/Verbose=false"});
  aortic::FSIProblem<2> problem(prm);
  problem.read_mesh();
  problem.setup();
  const auto info = problem.solve_steady();
  const auto f    = problem.compute_functionals(problem.solution);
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
  if (r.count("ux_A"))
    checks.push_back({"ux_A", 1e3 * f.probe_displacement.at(0)[0], 0.02});
  if (r.count("uy_A"))
    checks.push_back({"uy_A", 1e3 * f.probe_displacement.at(0)[1], 0.02});
  if (r.count("drag"))
    checks.push_back({"drag", f.force[0], 0.003});
  if (r.count("lift"))
    checks.push_back({"lift", f.force[1], 0.01});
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
