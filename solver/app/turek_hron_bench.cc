// The Turek-Hron benchmark table: steady cases on a sequence of meshes, transient cases at one
// coarse resolution, compared with the published values.
//
//   aortic_turek_hron_bench --cases CSM1,CFD1,FSI1 --levels 0,1,2 --transient-level 0
//       --mesh-dir build/benchmarks --work-dir build/benchmarks
//       --output results/benchmarks/turek_hron.csv [--case-dir solver/cases/turek_hron]
//       [--set "Subsection/Entry=value" ...] [--resume]
//       [--refine N] [--continue-from DIR --continue-for SECONDS]
//
// Transient runs write checkpoints to their work folders; --resume continues each from its
// checkpoint (one written with other parameters is refused, naming the entry).
// --refine N refines each level's mesh N times globally; its rows are those of level L + N.
// --continue-from DIR starts each transient case from the end of its finished run in
// DIR/<case>_level<L> (its checkpoint there: the benchmark runs' steps are a multiple of the
// checkpoint interval) and runs it --continue-for seconds [s] further: with --refine, a
// periodic state reached on one level is carried to a finer one in a few periods instead of
// a whole run from rest.
// Meshes are expected as <mesh-dir>/turek_hron_level<L>.msh (the bench target writes them with
// python -m meshing). The CSV has the columns
//   case,level,dofs,dt,wall_s,newton_steps,quantity,value,reference,rel_error
// with displacements in mm and forces in N/m; periodic quantities (transient cases) give rows
// <q>_mean, <q>_amplitude ((max-min)/2 over the last period of the slowest quantity) and
// <q>_frequency [Hz] from the last third of the run (aortic/periodic.h). The reference values
// are read from the case folder: <case-dir>/turek_hron_2006.json (the published ones) and, for
// FSI2 and FSI3, <case-dir>/featflow_level4.json (the Featflow group's refined ones, which says
// why). Each row is judged against its target, <case-dir>/targets.json, by the rule of
// aortic/benchmark_verdict.h; the CSV goes on with the columns
//   refined,rel_error_refined,target,judged_against,judged_error,judged_relative_to,verdict,
//   verdict_text
// (verdict: met, NOT met, failed, "below level N" where the case's targets hold from level N
// on, or empty without a target), and the printed table says the same.
//
// Exit status: 0 when every row with a target meets it, 4 when one does not (or a run failed;
// the whole table is written and printed first, and the rows are named), 1 for bad options or
// unreadable reference files, before any case runs.
#include <aortic/benchmark_verdict.h>
#include <aortic/fsi.h>
#include <aortic/periodic.h>
#include <aortic/statistics_table.h>

#include <deal.II/base/mpi.h>

#include <boost/property_tree/json_parser.hpp>
#include <boost/property_tree/ptree.hpp>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <map>
#include <memory>
#include <sstream>

namespace
{
  namespace fs = std::filesystem;

  using aortic::benchmark::Row;

  /** A bad option or reference file: main says so and exits with 1 before (more) cases run. */
  struct UsageError : std::runtime_error
  {
    using std::runtime_error::runtime_error;
  };

  std::vector<std::string>
  split(const std::string &s, const char sep)
  {
    std::vector<std::string> out;
    std::stringstream        in(s);
    std::string              item;
    while (std::getline(in, item, sep))
      if (!item.empty())
        out.push_back(item);
    return out;
  }

  double
  sum(const std::vector<double> &v)
  {
    double total = 0.;
    for (const double x : v)
      total += x;
    return total;
  }

  /** The command line: the options with their defaults, --set entries, --resume. */
  struct Options
  {
    std::map<std::string, std::string> opt = {{"--cases", "CSM1,CSM2,CFD1,CFD2,FSI1,CSM3,FSI2,FSI3"},
                                              {"--levels", "0,1,2"},
                                              {"--transient-level", "0"},
                                              {"--mesh-dir", "build/benchmarks"},
                                              {"--work-dir", "build/benchmarks"},
                                              {"--case-dir", "solver/cases/turek_hron"},
                                              {"--output", "results/benchmarks/turek_hron.csv"},
                                              {"--refine", "0"},
                                              {"--continue-from", ""},
                                              {"--continue-for", "0"}};
    std::vector<std::string> overrides;
    bool                     resume       = false;
    bool                     help         = false;
    unsigned int             refine       = 0;
    double                   continue_for = 0.; // s

    void
    usage(std::ostream &out) const
    {
      out << "usage: aortic_turek_hron_bench [--option value ...] [--set \"Subsection/Entry=value\" ...]\n"
             "                               [--resume]\n"
             "--resume: continue each transient run from the checkpoint in its work folder (written\n"
             "every Output/Checkpoint interval steps), if there is one; without it they start at t = 0.\n"
             "--refine N: refine each level's mesh N times; the rows are level L + N's.\n"
             "--continue-from DIR: start each transient case from the end of its finished run in\n"
             "DIR/<case>_level<L> and run it --continue-for seconds [s] further.\n"
             "options and their defaults:\n";
      for (const auto &[key, value] : opt)
        out << "  " << std::left << std::setw(18) << key << value << "\n";
    }
  };

  /** The options of @p argv; throws UsageError (after printing the usage) for a bad one. */
  Options
  parse_options(const int argc, char **argv)
  {
    Options o;
    for (int i = 1; i < argc; i += 2)
      {
        const std::string key = argv[i];
        if (key == "--help" || key == "-h")
          {
            o.help = true;
            return o;
          }
        if (key == "--resume")
          {
            o.resume = true;
            --i; // a flag, without a value
            continue;
          }
        if (i + 1 == argc)
          {
            std::cerr << "option " << key << " needs a value\n";
            o.usage(std::cerr);
            throw UsageError("");
          }
        if (key == "--set")
          o.overrides.emplace_back(argv[i + 1]);
        else if (o.opt.count(key))
          o.opt[key] = argv[i + 1];
        else
          {
            std::cerr << "unknown option " << key << "\n";
            o.usage(std::cerr);
            throw UsageError("");
          }
      }
    try
      {
        const int n = std::stoi(o.opt["--refine"]);
        if (n < 0 || n > 4)
          throw std::out_of_range("outside 0..4");
        o.refine       = static_cast<unsigned int>(n);
        for (const auto &level : split(o.opt["--levels"] + "," + o.opt["--transient-level"], ','))
          if (level.find_first_not_of("0123456789") != std::string::npos || level.size() > 1)
            throw std::out_of_range("--levels and --transient-level are mesh levels 0..9, got " +
                                    level);
        o.continue_for = std::stod(o.opt["--continue-for"]);
        if (!o.opt["--continue-from"].empty() && !(o.continue_for > 0.))
          throw std::out_of_range("--continue-from needs a positive --continue-for [s]");
        if (o.opt["--continue-from"].empty() && o.continue_for != 0.)
          throw std::out_of_range("--continue-for is for a run continued with --continue-from");
        if (!o.opt["--continue-from"].empty() &&
            fs::weakly_canonical(o.opt["--continue-from"]) == fs::weakly_canonical(o.opt["--work-dir"]))
          throw std::out_of_range("--continue-from must not be the --work-dir, whose runs start over");
      }
    catch (const std::exception &e)
      {
        throw UsageError("--refine " + o.opt["--refine"] + " / --continue-for " +
                         o.opt["--continue-for"] + " / --levels " + o.opt["--levels"] + ": " +
                         e.what());
      }
    return o;
  }

  /** The case folder's data: the published and the refined values, and the targets. */
  struct References
  {
    boost::property_tree::ptree                 published, refined;
    std::unique_ptr<aortic::benchmark::Targets> targets;
  };

  /** All three files of @p case_dir, read before any case runs so that a missing or broken
   *  file costs nothing; throws UsageError naming the file. */
  References
  read_references(const fs::path &case_dir)
  {
    References refs;
    for (const auto &[file, what] : std::vector<std::pair<std::string, std::string>>{
           {"turek_hron_2006.json", "the published reference values"},
           {"featflow_level4.json", "the refined reference values"},
           {"targets.json", "the targets"}})
      try
        {
          const std::string path = (case_dir / file).string();
          if (file == "targets.json")
            refs.targets = std::make_unique<aortic::benchmark::Targets>(path);
          else
            {
              auto &tree = file == "turek_hron_2006.json" ? refs.published : refs.refined;
              boost::property_tree::read_json(path, tree);
              tree.get_child("reference");
            }
        }
      catch (const std::exception &e)
        {
          throw UsageError("--case-dir " + case_dir.string() + ": cannot read " + what + " (" +
                           file + "): " + e.what());
        }
    return refs;
  }

  /** Where a continued run (--continue-from) starts, and what its source run cost. */
  struct Continuation
  {
    std::vector<std::string> overrides; // Time/Initial state and Time/End time
    std::string              from;      // ", from the end of DIR at t = T s"
    unsigned int             newton = 0;
    double                   wall   = 0.; // s
  };

  /** The finished run in @p source continued for @p seconds [s]. Its end, its table's last
   *  row, must be its last checkpoint: a run that failed, or whose steps are not a multiple
   *  of Output/Checkpoint interval, has none at its end. Throws UsageError. */
  Continuation
  continuation(const fs::path &source, const double seconds)
  {
    Continuation c;
    double       t_source = NAN, t_checkpoint = NAN;
    try
      {
        auto data = aortic::read_statistics_table(source / "statistics.txt");
        if (data["time[s]"].empty())
          throw std::runtime_error("no table rows in statistics.txt");
        t_source = data["time[s]"].back();
        // A continued run's result costs the source run too.
        c.newton     = static_cast<unsigned int>(sum(data["newton_iterations[1]"]));
        c.wall       = sum(data["wall_time[s]"]);
        t_checkpoint = aortic::checkpoint_time((source / "checkpoint.bin").string());
      }
    catch (const std::exception &e)
      {
        throw UsageError("--continue-from: " + source.string() +
                         " holds no finished run (statistics.txt and checkpoint.bin): " + e.what());
      }
    if (!(std::abs(t_checkpoint - t_source) <= 1e-9 * std::max(1., t_source)))
      {
        std::ostringstream msg;
        msg << "--continue-from: the run in " << source.string() << " ended at t = " << t_source
            << " s, its last checkpoint is of t = " << t_checkpoint
            << " s (it failed, or its steps are not a multiple of Output/Checkpoint interval)";
        throw UsageError(msg.str());
      }
    std::ostringstream end;
    end << std::setprecision(12) << t_source + seconds;
    std::ostringstream said;
    said << ", from the end of " << source.string() << " at t = " << t_source << " s";
    c.from      = said.str();
    c.overrides = {"Time/Initial state=" + (source / "checkpoint.bin").string(),
                   "Time/End time=" + end.str()};
    return c;
  }

  /** A steady case's rows: the quantities of its reference at the solved state. */
  void
  steady_rows(aortic::FSIProblem<2> &problem, const std::string &name, const unsigned int level,
              const boost::property_tree::ptree &published,
              const std::chrono::steady_clock::time_point start, std::vector<Row> &rows)
  {
    const auto   info = problem.solve_steady();
    const auto   f    = problem.compute_functionals(problem.get_solution());
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    const std::map<std::string, double> values = {{"ux_A", 1e3 * f.probe_displacement.at(0)[0]},
                                                  {"uy_A", 1e3 * f.probe_displacement.at(0)[1]},
                                                  {"drag", f.force[0]},
                                                  {"lift", f.force[1]}};
    for (const auto &[q, v] : values)
      if (published.count(q))
        rows.push_back({name, level, problem.n_dofs(), 0., wall, info.iterations, q, v,
                        published.get<double>(q)});
  }

  /** A transient case's rows, from the table the finished run wrote into @p out: every
   *  quantity's mean, amplitude and frequency over the same last period, the slowest one's
   *  (periodic.h says why). The run's cost is its steps' wall times, those before a resume
   *  included (setup and output add seconds to runs of many minutes), and for a continued run
   *  those of the run it continues. */
  void
  transient_rows(const aortic::FSIProblem<2> &problem, const std::string &name,
                 const unsigned int level, const fs::path &out, const References &refs,
                 const Continuation &source, std::vector<Row> &rows)
  {
    const auto &published = refs.published.get_child("reference").get_child(name);
    auto        data      = aortic::read_statistics_table(out / "statistics.txt");
    const unsigned int newton =
      static_cast<unsigned int>(sum(data["newton_iterations[1]"])) + source.newton;
    const double wall = sum(data["wall_time[s]"]) + source.wall;
    const std::map<std::string, std::pair<std::string, double>> series = {
      {"ux_A", {"probe0_ux[m]", 1e3}},
      {"uy_A", {"probe0_uy[m]", 1e3}},
      {"drag", {"drag[N/m]", 1.}},
      {"lift", {"lift[N/m]", 1.}}};
    std::vector<std::string>         quantities;
    std::vector<std::vector<double>> signals;
    for (const auto &[q, column] : series)
      if (published.count(q))
        {
          quantities.push_back(q);
          signals.push_back(data[column.first]);
          for (auto &v : signals.back())
            v *= column.second;
        }
    const auto   summaries = aortic::periodic_summaries(data["time[s]"], signals);
    const double dt        = problem.get_parameters().time.time_step;
    for (std::size_t k = 0; k < quantities.size(); ++k)
      {
        const std::string             &q = quantities[k];
        const aortic::PeriodicSummary &p = summaries[k];
        std::cout << "  " << q << ": " << p.periods
                  << " complete period(s) in the last third of the run" << std::endl;
        std::vector<double> published_values;
        for (const auto &item : published.get_child(q))
          published_values.push_back(item.second.get_value<double>());
        std::vector<double> refined_values(3, NAN);
        if (const auto of_case = refs.refined.get_child("reference").get_child_optional(
              boost::property_tree::ptree::path_type(name + "/" + q, '/')))
          {
            refined_values.clear();
            for (const auto &item : *of_case)
              refined_values.push_back(item.second.get_value<double>());
          }
        const unsigned int n = problem.n_dofs();
        rows.push_back({name, level, n, dt, wall, newton, q + "_mean", p.mean,
                        published_values.at(0), refined_values.at(0)});
        rows.push_back({name, level, n, dt, wall, newton, q + "_amplitude", p.amplitude,
                        published_values.at(1), refined_values.at(1)});
        rows.push_back({name, level, n, dt, wall, newton, q + "_frequency", p.frequency,
                        published_values.at(2), refined_values.at(2)});
      }
  }

  /** One case on one level: its rows, or one "failed" row with its size, time step [s] and
   *  wall time [s] when the run fails. */
  void
  run_case(const Options &o, const References &refs, const std::string &name,
           const bool transient, const std::string &level_s, std::vector<Row> &rows)
  {
    auto              opt   = o.opt;
    const unsigned int level = std::stoi(level_s) + o.refine; // of the mesh run on
    const std::string  mesh =
      (fs::path(opt["--mesh-dir"]) / ("turek_hron_level" + level_s + ".msh")).string();
    const std::string out =
      (fs::path(opt["--work-dir"]) / (name + "_level" + std::to_string(level))).string();
    std::vector<std::string> overrides = {"Mesh/File=" + mesh, "Output/Directory=" + out,
                                          "Output/Verbose=false"};
    if (!transient)
      overrides.push_back("Output/Write snapshots=false");
    if (o.refine > 0)
      overrides.push_back("Mesh/Global refinements=" + std::to_string(o.refine));
    Continuation source;
    if (transient && !opt["--continue-from"].empty())
      {
        source = continuation(fs::path(opt["--continue-from"]) / (name + "_level" + level_s),
                              o.continue_for);
        overrides.insert(overrides.end(), source.overrides.begin(), source.overrides.end());
      }
    overrides.insert(overrides.end(), o.overrides.begin(), o.overrides.end());
    std::cout << "== " << name << " on level " << level << (transient ? " (transient)" : "")
              << source.from << std::endl;
    const auto   start     = std::chrono::steady_clock::now();
    unsigned int dofs      = 0;
    double       time_step = 0.;
    try
      {
        dealii::ParameterHandler handler;
        const auto               prm = aortic::read_parameters(
          (fs::path(opt["--case-dir"]) / (name + ".prm")).string(), 2, handler, overrides);
        aortic::FSIProblem<2> problem(prm);
        if (transient)
          {
            // Checkpoints, so that an interrupted run of hours can be continued.
            problem.parameter_fingerprint = aortic::restart_fingerprint(handler);
            problem.restart               = o.resume;
            if (!o.resume)
              fs::remove(fs::path(out) / "checkpoint.bin");
          }
        problem.read_mesh();
        problem.setup();
        dofs      = problem.n_dofs();
        time_step = transient ? prm.time.time_step : 0.;
        if (!transient)
          steady_rows(problem, name, level, refs.published.get_child("reference").get_child(name),
                      start, rows);
        else
          {
            problem.run();
            transient_rows(problem, name, level, out, refs, source, rows);
          }
        // Where the run's time went: assembly of residual and Jacobian, factorizations,
        // back-substitutions (each with its iterative refinement), output.
        problem.get_timer().print_summary();
      }
    catch (const std::exception &e)
      {
        std::cerr << "  " << name << " level " << level << " failed: " << e.what() << std::endl;
        const double wall =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
        rows.push_back({name, level, dofs, time_step, wall, 0, "failed", NAN, NAN});
      }
  }

  /** The CSV with every row and its verdict, written atomically to @p path. */
  void
  write_csv(const std::string &path, const std::vector<Row> &rows,
            const std::vector<aortic::benchmark::Verdict> &verdicts)
  {
    if (const fs::path folder = fs::path(path).parent_path(); !folder.empty())
      fs::create_directories(folder);
    {
      std::ofstream csv(path + ".tmp");
      csv << "case,level,dofs,dt,wall_s,newton_steps,quantity,value,reference,rel_error,"
             "refined,rel_error_refined,target,judged_against,judged_error,judged_relative_to,"
             "verdict,verdict_text\n"
          << std::setprecision(10);
      for (std::size_t i = 0; i < rows.size(); ++i)
        {
          const Row                       &row = rows[i];
          const aortic::benchmark::Verdict &v   = verdicts[i];
          csv << row.case_name << "," << row.level << "," << row.dofs << "," << row.dt << ","
              << row.wall << "," << row.newton << "," << row.quantity << "," << row.value << ","
              << row.reference << "," << (row.value - row.reference) / std::abs(row.reference)
              << "," << row.refined << "," << (row.value - row.refined) / std::abs(row.refined)
              << "," << v.target << "," << v.against << "," << v.error << ","
              << (std::isnan(v.target) ? "" : v.of_amplitude ? "amplitude" : "reference") << ","
              << v.state << ",\"" << aortic::benchmark::describe(v) << "\"\n"; // has commas
        }
    }
    fs::rename(path + ".tmp", path);
  }

  /** The printed table: each row's errors against both references and its verdict. Returns
   *  the rows that miss their target, named. */
  std::vector<std::string>
  print_table(const std::vector<Row> &rows, const std::vector<aortic::benchmark::Verdict> &verdicts)
  {
    std::cout << "\n" << std::left << std::setw(6) << "case" << std::setw(6) << "level" << std::right
              << std::setw(9) << "DoFs" << std::setw(9) << "wall[s]" << std::setw(8) << "Newton"
              << "  " << std::left << std::setw(19) << "quantity" << std::right << std::setw(13)
              << "value" << std::setw(11) << "2006" << std::setw(10) << "rel.err" << std::setw(11)
              << "refined" << std::setw(10) << "rel.err"
              << "  verdict (target, of what, against which)\n";
    std::vector<std::string> missed;
    for (std::size_t i = 0; i < rows.size(); ++i)
      {
        const Row &row = rows[i];
        std::cout << std::left << std::setw(6) << row.case_name << std::setw(6) << row.level
                  << std::right << std::setw(9) << row.dofs << std::setw(9) << std::fixed
                  << std::setprecision(2) << row.wall << std::setw(8) << row.newton << "  "
                  << std::left << std::setw(19) << row.quantity << std::right << std::setw(13)
                  << std::setprecision(5) << row.value << std::setw(11) << row.reference
                  << std::setw(9) << std::setprecision(3)
                  << 100 * (row.value - row.reference) / std::abs(row.reference) << "%";
        if (std::isnan(row.refined))
          std::cout << std::setw(21) << "";
        else
          std::cout << std::setw(11) << std::setprecision(5) << row.refined << std::setw(9)
                    << std::setprecision(3)
                    << 100 * (row.value - row.refined) / std::abs(row.refined) << "%";
        std::cout << "  " << aortic::benchmark::describe(verdicts[i]) << std::defaultfloat << "\n";
        if (verdicts[i].missed())
          missed.push_back(row.case_name + " level " + std::to_string(row.level) + " " +
                           row.quantity + ": " + aortic::benchmark::describe(verdicts[i]));
      }
    return missed;
  }
} // namespace

int
main(int argc, char **argv)
{
  dealii::Utilities::MPI::MPI_InitFinalize mpi(argc, argv, 1);
  Options    o;
  References refs;
  try
    {
      o = parse_options(argc, argv);
      if (o.help)
        {
          o.usage(std::cout);
          return 0;
        }
      refs = read_references(o.opt["--case-dir"]);
      for (const auto &name : split(o.opt["--cases"], ','))
        if (!refs.published.get_child("reference").get_child_optional(name))
          throw UsageError("--cases: " + name + " is not a Turek-Hron case of " +
                           o.opt["--case-dir"] + "/turek_hron_2006.json");
    }
  catch (const UsageError &e)
    {
      if (*e.what())
        std::cerr << "Error: " << e.what() << std::endl;
      return 1;
    }

  std::vector<Row>               rows;
  const std::vector<std::string> transient_cases = {"CFD3", "CSM3", "FSI2", "FSI3"};
  try
    {
      for (const auto &name : split(o.opt["--cases"], ','))
        {
          const bool transient =
            std::find(transient_cases.begin(), transient_cases.end(), name) != transient_cases.end();
          for (const auto &level : transient ? std::vector<std::string>{o.opt["--transient-level"]} :
                                               split(o.opt["--levels"], ','))
            run_case(o, refs, name, transient, level, rows);
        }
    }
  catch (const UsageError &e)
    {
      std::cerr << "Error: " << e.what() << std::endl;
      return 1;
    }

  // Every row's verdict (aortic/benchmark_verdict.h), then the CSV and the printed table.
  std::vector<aortic::benchmark::Verdict> verdicts;
  for (const auto &row : rows)
    verdicts.push_back(aortic::benchmark::judge(row, rows, *refs.targets));
  write_csv(o.opt["--output"], rows, verdicts);
  const std::vector<std::string> missed = print_table(rows, verdicts);
  std::cout << "\nwrote " << o.opt["--output"] << std::endl;
  if (!missed.empty())
    {
      std::cerr << "\n" << missed.size() << " benchmark target(s) NOT met:\n";
      for (const auto &m : missed)
        std::cerr << "  " << m << "\n";
      return 4;
    }
  return 0;
}
