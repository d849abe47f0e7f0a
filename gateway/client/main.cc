// cellplan: the client a cell controller runs.
//   cellplan plan --cell CELL.yaml --task TASK --out plan.json [--urscript plan.script]
//                 [--gateway ENDPOINT] [--deadline-ms N]
//                 [--view plan.html]
//   cellplan view plan.json --cell CELL.yaml [--task TASK] [-o plan.html]
//   cellplan gen-task --workpieces N --seed S [--format yaml|txt] [--out FILE]
//   cellplan health ENDPOINT [--service NAME]
//   cellplan keygen PREFIX                 (a CurveZMQ key pair: PREFIX.key, PREFIX.pub)
// plan and health take --curve-secret-key-file / --curve-server-key-file for a CURVE server.
// Exit codes: 0 complete, 3 PARTIAL, 2 bad input, 4 unavailable or deadline passed, 5 request over
// a documented cap or a service's memory budget (RESOURCE_EXHAUSTED), 1 other errors.
#include <sys/stat.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <memory>
#include <sstream>

#include "cellplan/v1/health.pb.h"
#include "common/config/cell_file.h"
#include "common/kinematics/robot_proto.h"
#include "common/rpc/client.h"
#include "common/rpc/curve.h"
#include "gateway/client/gen_task.h"
#include "gateway/client/plan_output.h"
#include "gateway/client/task_file.h"
#include "gateway/client/view/view_data.h"
#include "gateway/client/view/view_page.h"

namespace cellplan::client {
namespace {

constexpr int kExitOk = 0, kExitOther = 1, kExitBadInput = 2, kExitPartial = 3,
              kExitUnavailable = 4, kExitTooLarge = 5;

int ExitCodeFor(const Status& s) {
  switch (s.code) {
    case StatusCode::kOk: return kExitOk;
    case StatusCode::kInvalidArgument: return kExitBadInput;
    case StatusCode::kResourceExhausted: return kExitTooLarge;
    case StatusCode::kUnavailable:
    case StatusCode::kDeadlineExceeded: return kExitUnavailable;
    default: return kExitOther;
  }
}

void PrintError(const Status& s) {
  std::fprintf(stderr, "cellplan: error: %s%s%s [%s]\n", s.message.c_str(),
               s.field.empty() ? "" : " (field ", s.field.empty() ? "" : (s.field + ")").c_str(),
               StatusCodeName(s.code));
}

bool WriteFile(const std::string& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out << text;
  out.close();
  if (!out) {
    std::fprintf(stderr, "cellplan: error: cannot write %s\n", path.c_str());
    return false;
  }
  return true;
}

RobotInfo RobotInfoFrom(const v1::RobotModel& msg) {
  kinematics::RobotModel r = kinematics::RobotFromProto(msg, "robot");
  RobotInfo info;
  info.model = r.model;
  for (const auto& n : r.joint_names) info.joint_names.push_back(n);
  for (int j = 0; j < kinematics::kDof; ++j) {
    info.v_max.push_back(r.v_max[j]);
    info.a_max.push_back(r.a_max[j]);
  }
  info.tcp_offset_z = r.tcp_offset_z;
  const Eigen::Matrix4d m = r.base.matrix();
  for (int i = 0; i < 4; ++i)
    for (int k = 0; k < 4; ++k) info.base_pose.push_back(m(i, k));
  return info;
}

double SecondsSince(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// A progress bar on a terminal, plain log lines otherwise (both on stderr).
class Progress {
 public:
  Progress() : tty_(isatty(STDERR_FILENO)), t0_(std::chrono::steady_clock::now()) {}
  void On(const v1::PlanEvent& e) {
    switch (e.event_case()) {
      case v1::PlanEvent::kAccepted:
        Log("accepted: " + std::to_string(e.accepted().workpieces()) + " workpieces");
        break;
      case v1::PlanEvent::kIkDone: {
        const auto& w = e.ik_done().workpiece();
        ++ik_;
        if (!tty_)
          Log("ik: " + w.id() + ": " + std::to_string(w.grasp_size()) + " grasp, " +
              std::to_string(w.putaway_size()) + " put-down configurations" +
              (w.feasible() ? "" : " - unreachable: " + w.reason()));
        Bar();
        break;
      }
      case v1::PlanEvent::kSequence: {
        const auto& s = e.sequence();
        char buf[160];
        std::snprintf(buf, sizeof buf, "sequence (round %u): %d picks, %.3f s straight motion, %s%s",
                      s.round(), s.order_size(), s.sequence_motion_time_s(), s.solver().c_str(),
                      s.proven_optimal() ? " (optimal)" : "");
        Log(buf);
        break;
      }
      case v1::PlanEvent::kSegment: {
        const auto& s = e.segment();
        segments_ = s.index() + 1;
        count_ = s.count();
        if (!tty_) {
          char buf[200];
          std::snprintf(buf, sizeof buf, "segment %u/%u: %s -> %s (%s, %.3f s)", s.index() + 1,
                        s.count(), s.from().c_str(), s.to().c_str(),
                        s.segment().planner().c_str(), s.segment().duration_s());
          Log(buf);
        }
        Bar();
        break;
      }
      case v1::PlanEvent::kSummary: Done(); break;
      default: break;
    }
  }
  void Done() {
    if (tty_ && bar_shown_) std::fprintf(stderr, "\n");
    bar_shown_ = false;
  }

 private:
  void Log(const std::string& line) {
    if (tty_ && bar_shown_) std::fprintf(stderr, "\r\033[K");
    std::fprintf(stderr, "[cellplan %7.3f s] %s\n", SecondsSince(t0_), line.c_str());
    bar_shown_ = false;
    Bar();
  }
  void Bar() {
    if (!tty_ || count_ == 0) return;
    const int width = 30;
    const int filled = static_cast<int>(width * double(segments_) / count_);
    std::string bar(filled, '#');
    bar.resize(width, '.');
    std::fprintf(stderr, "\r\033[K[%s] segments %u/%u  %.2f s", bar.c_str(), segments_, count_,
                 SecondsSince(t0_));
    std::fflush(stderr);
    bar_shown_ = true;
  }
  const bool tty_;
  const std::chrono::steady_clock::time_point t0_;
  uint32_t segments_ = 0, count_ = 0, ik_ = 0;
  bool bar_shown_ = false;
};

void PrintSummary(const CollectedPlan& plan) {
  const auto& s = plan.summary;
  const auto& t = s.timing();
  std::printf("\n  %-28s %s\n", "status", s.status() == v1::PLAN_PARTIAL ? "PARTIAL" : "OK");
  std::printf("  %-28s %d planned, %d unreachable (of %u)\n", "workpieces", s.order_size(),
              s.unreachable_size(), plan.workpieces);
  std::printf("  %-28s %.3f s (straight-line sequence %.3f s)\n", "motion time", s.motion_time_s(),
              s.sequence_motion_time_s());
  std::printf("  %-28s %s%s, %u re-sequencing rounds\n", "sequencing solver", s.solver().c_str(),
              s.proven_optimal() ? " (proven optimal)" : "", s.resequence_rounds());
  std::printf("  %-28s %9.1f ms\n", "planning: inverse kinematics", t.ik_ms());
  std::printf("  %-28s %9.1f ms\n", "planning: sequencing", t.sequencing_ms());
  std::printf("  %-28s %9.1f ms\n", "planning: path planning", t.path_planning_ms());
  std::printf("  %-28s %9.1f ms\n", "time to first segment", t.first_segment_ms());
  std::printf("  %-28s %9.1f ms\n", "planning: total", t.total_ms());
  for (const auto& u : s.unreachable())
    std::printf("  unreachable %-16s %s\n", u.workpiece().c_str(), u.reason().c_str());
}

// The viewer page of `plan_json` in the cell; throws StatusError on bad input.
std::string ViewPageText(const nlohmann::json& plan_json, const v1::RobotModel& robot,
                         const v1::CellModel& cell, const v1::Task* task) {
  return view::RenderViewPage(view::BuildViewData(plan_json, robot, cell, task).doc);
}

struct ViewArgs {
  std::string plan, cell, task, out;
};

int RunViewCommand(const ViewArgs& a) {
  std::string out = a.out;
  if (out.empty()) {
    const size_t dot = a.plan.rfind('.');
    const size_t slash = a.plan.rfind('/');
    out = (dot != std::string::npos && (slash == std::string::npos || dot > slash) ? a.plan.substr(0, dot) : a.plan) +
          ".html";
  }
  try {
    config::CellFile cell = config::LoadCellFile(a.cell);
    std::ifstream in(a.plan, std::ios::binary);
    if (!in) throw StatusError({StatusCode::kInvalidArgument, "cannot read " + a.plan, "plan"});
    nlohmann::json plan_json;
    try {
      plan_json = nlohmann::json::parse(in);
    } catch (const nlohmann::json::exception& e) {
      throw StatusError({StatusCode::kInvalidArgument, a.plan + ": not JSON: " + e.what(), "plan"});
    }
    v1::Task task;
    if (!a.task.empty()) {
      TaskContext ctx;
      ctx.robot = cell.robot;
      if (cell.cell.workpiece_types_size() > 0) ctx.default_type = cell.cell.workpiece_types(0).name();
      task = LoadTaskFile(a.task, ctx);
    }
    const std::string page = ViewPageText(plan_json, cell.robot, cell.cell, a.task.empty() ? nullptr : &task);
    if (!WriteFile(out, page)) return kExitOther;
    std::fprintf(stderr, "cellplan: wrote %s (%.1f MB)\n", out.c_str(), page.size() / 1e6);
    return kExitOk;
  } catch (const StatusError& e) {
    PrintError(e.status());
    return ExitCodeFor(e.status());
  }
}

// CurveZMQ towards the gateway (or the probed service): this client's secret key and the
// server's public key; both empty = plain ZeroMQ.
struct CurveArgs {
  std::string secret_key_file, server_key_file;
  void Apply(rpc::ClientOptions* o) const {
    o->curve_secret_key_file = secret_key_file;
    o->curve_server_key_file = server_key_file;
  }
  void AddTo(CLI::App* app) {
    app->add_option("--curve-secret-key-file", secret_key_file, "CurveZMQ: this client's secret key file")
        ->envname("CELLPLAN_CURVE_SECRET_KEY_FILE");
    app->add_option("--curve-server-key-file", server_key_file, "CurveZMQ: the server's public key file")
        ->envname("CELLPLAN_CURVE_SERVER_KEY_FILE");
  }
};

struct PlanArgs {
  std::string cell, task, out, urscript, view, gateway = "tcp://127.0.0.1:5600";
  int deadline_ms = 60000;
  double improve_budget_ms = 0;  // PlanOptions.improve_budget_ms (0 = the gateway's default)
  CurveArgs curve;
};

int RunPlanCommand(const PlanArgs& a) {
  v1::PlanRequest request;
  RobotInfo robot;
  try {
    config::CellFile cell = config::LoadCellFile(a.cell);
    TaskContext ctx;
    ctx.robot = cell.robot;
    if (cell.cell.workpiece_types_size() > 0) ctx.default_type = cell.cell.workpiece_types(0).name();
    *request.mutable_task() = LoadTaskFile(a.task, ctx);
    robot = RobotInfoFrom(cell.robot);
    *request.mutable_robot() = std::move(cell.robot);
    request.mutable_options()->set_improve_budget_ms(a.improve_budget_ms);
    *request.mutable_cell() = std::move(cell.cell);
  } catch (const StatusError& e) {
    PrintError(e.status());
    return ExitCodeFor(e.status());
  }
  CollectedPlan plan;
  plan.grasp_dwell_s = request.task().grasp_dwell_s();
  plan.putaway_dwell_s = request.task().putaway_dwell_s();

  rpc::ClientOptions co;
  co.endpoints = {a.gateway};
  co.max_attempts = 1;
  a.curve.Apply(&co);
  std::unique_ptr<rpc::Client> client_ptr;
  try {
    client_ptr = std::make_unique<rpc::Client>(co);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "cellplan: error: %s\n", e.what());
    return kExitBadInput;
  }
  rpc::Client& client = *client_ptr;
  rpc::CallOptions call;
  call.deadline = std::chrono::milliseconds(a.deadline_ms);
  Progress progress;
  Status stream_error;
  Status s = client.CallStream<v1::PlanEvent>(
      "cellplan.v1.Gateway/Plan", request,
      [&](const v1::PlanEvent& e) {
        progress.On(e);
        try {
          plan.Add(e);
        } catch (const StatusError& err) {
          if (stream_error.ok()) stream_error = err.status();
        }
      },
      call);
  progress.Done();
  if (s.ok() && !stream_error.ok()) s = stream_error;
  if (s.ok() && !plan.has_summary) s = {StatusCode::kDataLoss, "the plan stream ended without a summary", ""};
  if (!s.ok()) {
    PrintError(s);
    return ExitCodeFor(s);
  }
  if (!WriteFile(a.out, PlanJsonText(plan, robot))) return kExitOther;
  if (!a.urscript.empty() && !WriteFile(a.urscript, PlanToUrScript(plan))) return kExitOther;
  if (!a.view.empty()) {
    try {
      if (!WriteFile(a.view, ViewPageText(PlanToJson(plan, robot), request.robot(), request.cell(),
                                          &request.task()))) {
        return kExitOther;
      }
    } catch (const StatusError& e) {
      PrintError(e.status());
      return kExitOther;
    }
  }
  PrintSummary(plan);
  return plan.summary.status() == v1::PLAN_PARTIAL ? kExitPartial : kExitOk;
}

int RunGenTask(int n, uint64_t seed, const std::string& format, const std::string& out) {
  try {
    v1::Task task = GenerateDemoTask({n, seed});
    std::string text = format == "txt" ? TaskToText(task) : TaskToYaml(task);
    if (out.empty()) {
      std::fwrite(text.data(), 1, text.size(), stdout);
      return kExitOk;
    }
    return WriteFile(out, text) ? kExitOk : kExitOther;
  } catch (const StatusError& e) {
    PrintError(e.status());
    return kExitBadInput;
  }
}

// Writes <prefix>.key (secret, mode 0600) and <prefix>.pub (public), Z85.
int RunKeygen(const std::string& prefix) {
  try {
    const rpc::CurveKeyPair k = rpc::GenerateKeyPair();
    if (!WriteFile(prefix + ".key", "# cellplan CurveZMQ secret key (keep private)\n" + k.secret_key + "\n") ||
        !WriteFile(prefix + ".pub", k.public_key + "\n"))
      return kExitOther;
    ::chmod((prefix + ".key").c_str(), 0600);
    std::printf("%s\n", k.public_key.c_str());
    return kExitOk;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "cellplan: keygen: %s\n", e.what());
    return kExitOther;
  }
}

// The key set of a deployment (deploy/docker-compose.yml), made once; existing files are kept:
// gateway, services, probe and client key pairs; gateway.allow lists the client and probe keys
// (who may call the gateway), services.allow the gateway and probe keys (who may call ik, seq,
// path). The probe key is the operator's: the health checks use it.
int RunKeygenDir(const std::string& dir) {
  const auto exists = [](const std::string& p) { return ::access(p.c_str(), F_OK) == 0; };
  for (const char* name : {"gateway", "services", "probe", "client"}) {
    const std::string prefix = dir + "/" + name;
    if (exists(prefix + ".key") && exists(prefix + ".pub")) continue;
    if (RunKeygen(prefix) != kExitOk) return kExitOther;
  }
  try {
    const auto pub = [&](const char* name) { return rpc::LoadPublicKeyFile(dir + "/" + name + ".pub") + "\n"; };
    if (!exists(dir + "/gateway.allow") && !WriteFile(dir + "/gateway.allow", pub("client") + pub("probe")))
      return kExitOther;
    if (!exists(dir + "/services.allow") && !WriteFile(dir + "/services.allow", pub("gateway") + pub("probe")))
      return kExitOther;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "cellplan: keygen: %s\n", e.what());
    return kExitOther;
  }
  return kExitOk;
}

int RunHealth(const std::string& endpoint, const std::string& service, int timeout_ms,
              const CurveArgs& curve) {
  std::vector<std::string> names;
  if (service.empty()) {
    names = {"cellplan.v1.Gateway", "cellplan.v1.IkService", "cellplan.v1.SequencingService",
             "cellplan.v1.PathService"};
  } else {
    names = {service.find('.') == std::string::npos ? "cellplan.v1." + service : service};
  }
  rpc::ClientOptions co;
  co.endpoints = {endpoint};
  co.max_attempts = 1;
  co.unavailable_after = std::chrono::milliseconds(timeout_ms);
  curve.Apply(&co);
  try {
    rpc::Client client(co);
    Status last;
    for (const auto& name : names) {
      v1::HealthRequest req;
      v1::HealthResponse resp;
      rpc::CallOptions call;
      call.deadline = std::chrono::milliseconds(timeout_ms);
      call.idempotent = true;
      last = client.Call(name + "/Health", req, &resp, call);
      if (last.code == StatusCode::kUnavailable || last.code == StatusCode::kDeadlineExceeded) break;
      if (!last.ok()) continue;  // another service lives there: try the next name
      std::printf("%s at %s: %s (version %s, up %.1f s, %u in flight, %u workers)\n",
                  resp.service().empty() ? name.c_str() : resp.service().c_str(), endpoint.c_str(),
                  v1::HealthResponse::ServingStatus_Name(resp.status()).c_str(),
                  resp.version().c_str(), resp.uptime_s(), resp.in_flight(), resp.workers());
      return resp.status() == v1::HealthResponse::SERVING ? kExitOk : kExitOther;
    }
    std::fprintf(stderr, "cellplan: %s: not healthy: %s\n", endpoint.c_str(), last.ToString().c_str());
  } catch (const std::exception& e) {
    std::fprintf(stderr, "cellplan: %s: %s\n", endpoint.c_str(), e.what());
  }
  return kExitOther;
}

}  // namespace
}  // namespace cellplan::client

int main(int argc, char** argv) {
  using namespace cellplan::client;
  CLI::App app{"cellplan: plan pick-and-place cells through the cellplan gateway"};
  app.require_subcommand(1);

  PlanArgs plan;
  auto* p = app.add_subcommand("plan", "plan a task in a cell; writes plan.json");
  p->add_option("--cell", plan.cell, "cell file (YAML)")->required();
  p->add_option("--task", plan.task, "task file: YAML, or the thesis's plain-text format")->required();
  p->add_option("--out", plan.out, "plan.json to write")->required();
  p->add_option("--urscript", plan.urscript, "URScript program to write");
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
  std::string format = "yaml", gen_out;
  auto* g = app.add_subcommand("gen-task", "a random task for the demo cell (deploy/demo/cell.yaml)");
  g->add_option("--workpieces", n, "number of workpieces, 0..40")->check(CLI::Range(0, 40));
  g->add_option("--seed", seed, "random seed");
  g->add_option("--format", format, "yaml or txt")->check(CLI::IsMember({"yaml", "txt"}));
  g->add_option("--out", gen_out, "file to write (default: standard output)");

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
  if (*g) return RunGenTask(n, seed, format, gen_out);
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
