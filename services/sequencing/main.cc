// cellplan-seq: serves cellplan.v1.SequencingService, or solves one file offline:
//   cellplan-seq --solve instance.json [--solver auto|exact|heuristic] [--time-budget-ms X] [--seed N]
//   cellplan-seq --solve-gtsp file.gtsp [same options]
// The offline modes print JSON on stdout and exit 0, or print the error on stderr and exit 2.
#include <algorithm>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include <CLI/CLI.hpp>

#include "common/limits/budget_check.h"
#include "common/rpc/service_main.h"
#include "services/sequencing/lib/gtsp_file.h"
#include "services/sequencing/lib/gtsp_solver.h"
#include "services/sequencing/lib/instance_json.h"
#include "services/sequencing/lib/sequencing_service.h"
#include "services/sequencing/lib/sequencing_solver.h"

namespace {

using namespace cellplan;
using namespace cellplan::sequencing;

int Usage(const std::string& message) {
  std::cerr << "cellplan-seq: " << message << "\n"
            << "usage: cellplan-seq --solve instance.json | --solve-gtsp file.gtsp\n"
            << "         [--solver auto|exact|heuristic] [--time-budget-ms X] [--seed N]\n"
            << "   or: cellplan-seq [--endpoint ...] (serve; see --help)\n";
  return 2;
}

int Offline(int argc, char** argv) {
  std::string json_path, gtsp_path;
  SolveOptions options;
  bool solver_flag = false, budget_flag = false, seed_flag = false;
  SolveOptions flags;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&](const char* name) -> std::string {
      if (i + 1 >= argc) throw std::runtime_error(std::string(name) + " needs a value");
      return argv[++i];
    };
    if (a == "--solve") json_path = value("--solve");
    else if (a == "--solve-gtsp") gtsp_path = value("--solve-gtsp");
    else if (a == "--solver") flags.solver = ParseSolverChoice(value("--solver"), "--solver"), solver_flag = true;
    else if (a == "--time-budget-ms") {
      const double ms = std::stod(value("--time-budget-ms"));
      if (Status st = limits::CheckBudgetMs(ms, "--time-budget-ms"); !st.ok()) throw StatusError(st);
      flags.time_budget_ms = ms;
      budget_flag = ms > 0;  // 0 = the mode's default
    }
    else if (a == "--seed") flags.seed = std::stoull(value("--seed")), seed_flag = true;
    else throw std::runtime_error("unknown flag in offline mode: " + a);
  }
  if (json_path.empty() == gtsp_path.empty()) throw std::runtime_error("give exactly one of --solve, --solve-gtsp");
  if (!gtsp_path.empty()) options.time_budget_ms = 10000;
  nlohmann::json out;
  if (!json_path.empty()) {
    std::ifstream in(json_path);
    if (!in) throw StatusError(Status{StatusCode::kNotFound, "cannot open file", json_path});
    std::stringstream ss;
    ss << in.rdbuf();
    SequencingProblem problem = ParseInstanceJson(ss.str(), &options);
    if (solver_flag) options.solver = flags.solver;
    if (budget_flag) options.time_budget_ms = flags.time_budget_ms;
    if (seed_flag) options.seed = flags.seed;
    out = SolutionToJson(SolveSequencing(problem, options));
  } else {
    if (solver_flag) options.solver = flags.solver;
    if (budget_flag) options.time_budget_ms = flags.time_budget_ms;
    if (seed_flag) options.seed = flags.seed;
    const GtspFile file = ReadGtspFile(gtsp_path);
    out = GtspSolutionToJson(file, SolveGtsp(file.problem, options));
  }
  std::cout << out.dump(2) << std::endl;
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--solve") == 0 || std::strcmp(argv[i], "--solve-gtsp") == 0) {
      try {
        return Offline(argc, argv);
      } catch (const StatusError& e) {
        std::cerr << "cellplan-seq: " << e.status().ToString() << std::endl;
        return 2;
      } catch (const std::exception& e) {
        return Usage(e.what());
      }
    }
  }
  rpc::ServiceDescription description{"cellplan-seq", "cellplan.v1.SequencingService",
                                      "tcp://127.0.0.1:5602", "CELLPLAN_SEQ"};
  const auto offline_help = [](CLI::App& app) {
    app.footer(
        "Offline modes (no server; JSON on stdout, exit 0; an error on stderr, exit 2):\n"
        "  cellplan-seq --solve instance.json       solve a sequencing instance (JSON, see\n"
        "                                           services/sequencing/lib/instance_json.h)\n"
        "  cellplan-seq --solve-gtsp file.gtsp      solve a TSPLIB-style GTSP file\n"
        "  options for both: --solver auto|exact|heuristic, --time-budget-ms X (0 < X <= 600000;\n"
        "                    default 2000, 10000 for --solve-gtsp), --seed N");
  };
  return rpc::RunService(argc, argv, description, offline_help, [](rpc::Server& server) {
    server.AddUnary<cellplan::v1::SequenceRequest, cellplan::v1::SequenceResponse>(
        "cellplan.v1.SequencingService/Sequence",
        [](rpc::CallContext& ctx, const cellplan::v1::SequenceRequest& req,
           cellplan::v1::SequenceResponse* resp) {
          return HandleSequence(req, resp, ctx.deadline(), &ctx.memory());
        });
  });
}
