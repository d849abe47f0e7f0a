// cellplan: the client a cell controller runs.
//   cellplan plan --cell CELL.yaml --task TASK --out plan.json [--urscript plan.script]
//                 [--gateway ENDPOINT] [--deadline-ms N]
//                 [--view plan.html]
//   cellplan view plan.json --cell CELL.yaml [--task TASK] [-o plan.html]
//   cellplan gen-task --workpieces N --seed S [--format yaml|txt] [--layout grid|random] [--out FILE]
//   cellplan health ENDPOINT [--service NAME]
//   cellplan keygen PREFIX                 (a CurveZMQ key pair: PREFIX.key, PREFIX.pub)
// plan and health take --curve-secret-key-file / --curve-server-key-file for a CURVE server.
// Exit codes: 0 complete, 3 PARTIAL, 2 bad input, 4 unavailable or deadline passed, 5 request over
// a documented cap or a service's memory budget (RESOURCE_EXHAUSTED), 1 other errors
// (cli/exit_status.h). This file parses the command line; each subcommand is its own file in
// gateway/client/cli/ (NAME_command.h).
#include <CLI/CLI.hpp>
#include <cstdint>
#include <cstdio>
#include <string>

#include "gateway/client/cli/curve_args.h"
#include "gateway/client/cli/exit_status.h"
#include "gateway/client/cli/gen_task_command.h"
#include "gateway/client/cli/health_command.h"
#include "gateway/client/cli/keygen_command.h"
#include "gateway/client/cli/plan_command.h"
#include "gateway/client/cli/view_command.h"

int main(int argc, char** argv) {
  using namespace cellplan::client::cli;
  CLI::App app{"cellplan: plan pick-and-place cells through the cellplan gateway"};
  app.require_subcommand(1);

  PlanArgs plan;
  auto* p = app.add_subcommand("plan", "plan a task in a cell; writes plan.json");
  p->add_option("--cell", plan.cell, "cell file (YAML)")->required();
  p->add_option("--task", plan.task, "task file: YAML, or the thesis's plain-text format")->required();
  p->add_option("--out", plan.out, "plan.json to write")->required();
  p->add_option("--urscript", plan.urscript, "URScript program to write");
  p->add_flag("--urscript-movel", plan.urscript_movel,
              "linear moves as movel (the controller times them: the timing differs from the plan)");
  p->add_option("--view", plan.view, "viewer page to write (self-contained HTML, as `cellplan view`)");
  p->add_option("--gateway", plan.gateway, "gateway endpoint");
  p->add_option("--deadline-ms", plan.deadline_ms, "deadline for the whole plan")
      ->check(CLI::Range(1, 3600000));
  p->add_option("--improve-budget-ms", plan.improve_budget_ms,
                "time for path-aware improvement rounds of the order (0 = the gateway's default)")
      ->check(CLI::Range(0.0, 10000.0));
  plan.curve.AddTo(p);

  int n = 10;
  uint64_t seed = 1;
  std::string format = "yaml", gen_out, layout = "grid";
  auto* g = app.add_subcommand("gen-task", "a random task for the demo cell (deploy/demo/cell.yaml)");
  g->add_option("--workpieces", n, "number of workpieces, 0..40")->check(CLI::Range(0, 40));
  g->add_option("--seed", seed, "random seed");
  g->add_option("--format", format, "yaml or txt")->check(CLI::IsMember({"yaml", "txt"}));
  g->add_option("--out", gen_out, "file to write (default: standard output)");
  g->add_option("--layout", layout,
                "grid: spread evenly over the tray (default); random: anywhere, only kept from "
                "overlapping, so neighbours may block grasps (at most 24 pieces)")
      ->check(CLI::IsMember({"grid", "random"}));

  ViewArgs view;
  auto* v = app.add_subcommand("view", "write a self-contained HTML page showing a plan in 3D");
  v->add_option("plan", view.plan, "plan.json written by `cellplan plan`")->required();
  v->add_option("--cell", view.cell, "the cell file the plan was made in")->required();
  v->add_option("--task", view.task, "the task file: workpiece types, where unreachable ones lie");
  v->add_option("-o,--out", view.out, "HTML file to write (default: the plan's name with .html)");

  std::string endpoint, service;
  int timeout_ms = 2000;
  auto* h = app.add_subcommand("health", "probe a service's Health; exit 0 when SERVING");
  h->add_option("endpoint", endpoint, "e.g. tcp://127.0.0.1:5600")->required();
  h->add_option("--service", service,
                "cellplan.v1.Gateway, IkService, SequencingService or PathService (default: try all)");
  h->add_option("--timeout-ms", timeout_ms, "per probe")->check(CLI::Range(1, 60000));
  CurveArgs health_curve;
  health_curve.AddTo(h);

  std::string key_prefix, key_dir;
  auto* k = app.add_subcommand("keygen", "write a CurveZMQ key pair: PREFIX.key (secret), PREFIX.pub");
  k->add_option("prefix", key_prefix, "e.g. deploy/keys/alice");
  k->add_option("--dir", key_dir,
                "instead: the whole key set of a deployment in DIR (gateway, services, probe, "
                "client; gateway.allow, services.allow), keeping files that exist");

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    int rc = app.exit(e);
    return rc == 0 ? 0 : kExitBadInput;
  }
  if (*p) return RunPlanCommand(plan);
  if (*g) return RunGenTask(n, seed, format, gen_out, layout);
  if (*v) return RunViewCommand(view);
  if (*k) {
    if (key_dir.empty() == key_prefix.empty()) {
      std::fprintf(stderr, "cellplan: keygen: give a PREFIX or --dir DIR\n");
      return kExitBadInput;
    }
    return key_dir.empty() ? RunKeygen(key_prefix) : RunKeygenDir(key_dir);
  }
  return RunHealth(endpoint, service, timeout_ms, health_curve);
}
