// The product as a cell controller uses it: all four processes started by the real launcher, tasks
// sent by the real `cellplan` client, plan.json checked for what every valid plan must satisfy.
#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>

#include "tests/e2e/cluster.h"
#include "tests/e2e/mesh_recheck.h"
#include "tests/e2e/plan_checks.h"

namespace cellplan::e2e {
namespace {

using nlohmann::json;

class PlanE2E : public ::testing::Test {
 protected:
  void SetUp() override {
    ASSERT_TRUE(cluster_.started()) << cluster_.launch_log();
    dir_ = MakeTempDir("cellplan-plan");
  }

  std::string GenTask(int n, int seed, const std::string& format) {
    const RunResult r = cluster_.Client({"gen-task", "--workpieces", std::to_string(n), "--seed",
                                         std::to_string(seed), "--format", format});
    EXPECT_EQ(r.exit_code, 0) << r.err;
    return r.out;
  }

  static std::string DemoCell() { return SourceDir() + "/deploy/demo/cell.yaml"; }

  // Plans `task_text`; returns the client's result and fills `plan` when a plan file was written.
  RunResult PlanTask(const std::string& task_text, const std::string& ext, json* plan,
                     const std::string& cell = DemoCell()) {
    const std::string task = dir_ + "/task." + ext, out = dir_ + "/plan.json";
    std::remove(out.c_str());
    WriteFile(task, task_text);
    const RunResult r = cluster_.Client({"plan", "--cell", cell,
                                         "--task", task, "--out", out, "--urscript",
                                         dir_ + "/plan.script", "--deadline-ms", "60000"},
                                        std::chrono::seconds(90));
    const std::string text = ReadFile(out);
    if (!text.empty()) *plan = json::parse(text);
    return r;
  }

  // The plans are the demo cell's: every segment is also re-checked in its world (issue #15).
  static PlanExpectations WithCell(PlanExpectations e) {
    e.cell_file = SourceDir() + "/deploy/demo/cell.yaml";
    return e;
  }

  static PlanExpectations FromYaml(const std::string& text) {
    return ExpectationsFromYamlTask(text, SourceDir() + "/deploy/demo/cell.yaml");
  }

  void PlanYamlAndCheck(int n, int seed) {
    const std::string task = GenTask(n, seed, "yaml");
    json plan;
    const RunResult r = PlanTask(task, "yaml", &plan);
    ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
    const auto problems = CheckPlan(plan, FromYaml(task));
    for (const auto& p : problems) ADD_FAILURE() << p;
    for (const auto& p : MeshRecheck(plan, DemoCell())) ADD_FAILURE() << p;
    EXPECT_EQ(plan["order"].size(), static_cast<size_t>(n));
    EXPECT_FALSE(ReadFile(dir_ + "/plan.script").empty());
  }

  Cluster cluster_;
  std::string dir_;
};

TEST_F(PlanE2E, OneWorkpieceYaml) { PlanYamlAndCheck(1, 11); }

// Issue #15: gen-task tasks use approach and retreat (0.05 m each); every pick is transfer,
// grasp_approach, grasp_retreat, transfer, put_approach, put_retreat, and every linear segment is
// a straight TCP line within 1 mm (CheckPlan re-checks each by FK). 0 turns the moves off.
TEST_F(PlanE2E, ApproachAndRetreatAreStraightLinesInOrder) {
  const std::string task = GenTask(5, 16, "yaml");
  ASSERT_NE(task.find("approach: 0.05"), std::string::npos) << task;
  json plan;
  const RunResult r = PlanTask(task, "yaml", &plan);
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  for (const auto& p : CheckPlan(plan, FromYaml(task))) ADD_FAILURE() << p;
  for (const auto& p : MeshRecheck(plan, DemoCell())) ADD_FAILURE() << p;
  const auto& segs = plan["segments"];
  ASSERT_EQ(plan["order"].size(), 5u);
  ASSERT_EQ(segs.size(), 6u * 5 + 1);  // 2N+1 transfers and 4N linear moves
  const std::vector<std::string> pick = {"transfer",     "grasp_approach", "grasp_retreat",
                                         "transfer",     "put_approach",   "put_retreat"};
  for (size_t k = 0; k + 1 < segs.size(); ++k)
    EXPECT_EQ(segs[k]["kind"], pick[k % 6]) << "segment " << k;
  EXPECT_EQ(segs.back()["kind"], "transfer");
  double linear = 0;
  for (const auto& s : segs) {
    if (s["kind"] == "transfer") continue;
    EXPECT_EQ(s["planner"], "linear");
    EXPECT_LE(s["max_line_deviation_m"].get<double>(), 0.001);
    linear += s["duration_s"].get<double>();
  }
  EXPECT_GT(plan["linear_motion_s"].get<double>(), 0.0);
  EXPECT_LE(plan["linear_motion_s"].get<double>(), linear + 1e-9);  // dwell holds excluded
  EXPECT_NE(r.out.find("of which linear moves"), std::string::npos) << r.out;

  YAML::Node root = YAML::Load(task);
  root["approach"] = 0;
  root["retreat"] = 0;
  YAML::Emitter off;
  off << root;
  json flat;
  ASSERT_EQ(PlanTask(off.c_str(), "yaml", &flat).exit_code, 0);
  for (const auto& p : CheckPlan(flat, FromYaml(task))) ADD_FAILURE() << p;
  for (const auto& p : MeshRecheck(flat, DemoCell())) ADD_FAILURE() << p;
  EXPECT_EQ(flat["segments"].size(), 2u * 5 + 1);
  for (const auto& s : flat["segments"]) EXPECT_EQ(s["kind"], "transfer");
}
TEST_F(PlanE2E, TenWorkpiecesYaml) { PlanYamlAndCheck(10, 12); }
TEST_F(PlanE2E, FortyWorkpiecesYaml) { PlanYamlAndCheck(40, 13); }

// A cell engineer re-running a request gets the same trajectory: the exact sequencer, the roadmap
// and the smoothing do not depend on the machine's load.
TEST_F(PlanE2E, SameRequestGivesTheSamePlan) {
  ASSERT_TRUE(cluster_.WaitRoadmapsBuilt());
  const std::string task = GenTask(10, 21, "yaml");
  json a, b;
  ASSERT_EQ(PlanTask(task, "yaml", &a).exit_code, 0);
  ASSERT_EQ(PlanTask(task, "yaml", &b).exit_code, 0);
  EXPECT_EQ(a["order"], b["order"]);
  EXPECT_EQ(a["picks"], b["picks"]);
  ASSERT_EQ(a["segments"].size(), b["segments"].size());
  for (size_t k = 0; k < a["segments"].size(); ++k) {
    EXPECT_EQ(a["segments"][k]["planner"], b["segments"][k]["planner"]) << "segment " << k;
    EXPECT_EQ(a["segments"][k]["points"], b["segments"][k]["points"]) << "segment " << k;
  }
  EXPECT_EQ(a["motion_time_s"], b["motion_time_s"]);
}

TEST_F(PlanE2E, TenWorkpiecesThesisTextFormat) {
  const std::string task = GenTask(10, 14, "txt");
  json plan;
  const RunResult r = PlanTask(task, "txt", &plan);
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  for (const auto& p : CheckPlan(plan, WithCell(ExpectationsFromTextTask(task)))) ADD_FAILURE() << p;
  for (const auto& p : MeshRecheck(plan, DemoCell())) ADD_FAILURE() << p;
}

TEST_F(PlanE2E, PrecedenceIsHonoured) {
  std::string task = GenTask(6, 15, "yaml");
  YAML::Node root = YAML::Load(task);
  // Reverse the ids' natural order through constraints: wp5 before wp4 before ... before wp0.
  YAML::Node prec(YAML::NodeType::Sequence);
  std::vector<std::string> ids;
  for (const auto& wp : root["workpieces"]) ids.push_back(wp["id"].as<std::string>());
  for (size_t i = ids.size() - 1; i > 0; --i) {
    YAML::Node pair(YAML::NodeType::Sequence);
    pair.push_back(ids[i]);
    pair.push_back(ids[i - 1]);
    prec.push_back(pair);
  }
  root["precedence"] = prec;
  YAML::Emitter out;
  out << root;
  task = out.c_str();
  json plan;
  const RunResult r = PlanTask(task, "yaml", &plan);
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  const PlanExpectations e = FromYaml(task);
  ASSERT_EQ(e.precedence.size(), ids.size() - 1);
  for (const auto& p : CheckPlan(plan, e)) ADD_FAILURE() << p;
  for (const auto& p : MeshRecheck(plan, DemoCell())) ADD_FAILURE() << p;
  std::vector<std::string> reversed(ids.rbegin(), ids.rend());
  EXPECT_EQ(plan["order"].get<std::vector<std::string>>(), reversed);
}

TEST_F(PlanE2E, UnreachableWorkpieceGivesPartialWithItsReason) {
  std::string task = GenTask(3, 16, "txt");
  // Move wp1's grasp pose (line 5: start, end, wp0 grasp, wp0 put-down, wp1 grasp) 3 m away.
  std::istringstream in(task);
  std::string line, edited;
  for (int n = 1; std::getline(in, line); ++n) {
    if (n == 5) {
      std::istringstream ls(line);
      std::vector<double> m(16);
      for (double& v : m) ls >> v;
      m[3] += 3.0;
      line.clear();
      for (double v : m) line += std::to_string(v) + "\t";
    }
    edited += line + "\n";
  }
  json plan;
  const RunResult r = PlanTask(edited, "txt", &plan);
  EXPECT_EQ(r.exit_code, 3) << r.out << r.err;
  ASSERT_FALSE(plan.is_null()) << r.err;
  EXPECT_EQ(plan["status"], "PARTIAL");
  ASSERT_EQ(plan["unreachable"].size(), 1u);
  EXPECT_EQ(plan["unreachable"][0]["workpiece"], "wp1");
  EXPECT_FALSE(plan["unreachable"][0]["reason"].get<std::string>().empty());
  for (const auto& p : CheckPlan(plan, WithCell(ExpectationsFromTextTask(edited)))) ADD_FAILURE() << p;
  for (const auto& p : MeshRecheck(plan, DemoCell())) ADD_FAILURE() << p;
}

// Issue 12: the demo cell's real UR5 (its URDF meshes, planned on the pinned covering spheres and
// convex parts) plans the demo cell, and every segment is free on the exact meshes when re-checked
// densely without the spheres (MeshRecheck: FCL mesh-mesh, exact BVH). The other demo plans of this
// suite get the same re-check; this one also checks that it is dense.
TEST_F(PlanE2E, RealUr5PlanIsFreeOnTheExactMeshes) {
  const std::string task = GenTask(2, 18, "yaml");
  json plan;
  const RunResult r = PlanTask(task, "yaml", &plan);
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  for (const auto& p : CheckPlan(plan, FromYaml(task))) ADD_FAILURE() << p;
  EXPECT_EQ(plan["status"], "OK");
  EXPECT_EQ(plan["order"].size(), 2u);
  MeshRecheckStats stats;
  for (const auto& p : MeshRecheck(plan, DemoCell(), {}, &stats)) ADD_FAILURE() << p;
  EXPECT_EQ(stats.segments, static_cast<int>(plan["segments"].size()));
  EXPECT_GT(stats.configurations, 100 * stats.segments / 10);  // dense: many states per segment
}

// Issue 12's benchmark question, and the re-check's teeth: plans of the capsule model (the demo
// demo cell with the capsule preset, tests/data/cells/demo_capsules.yaml) re-checked on the real
// UR5's exact meshes in the same cell (the demo cell). The capsules do not cover the
// real arm (deploy/robots/README.md: the demo plan drove the wrist-1 housing 5 mm into the post),
// so some of these plans are not free on the meshes; the count is tests/bench/REPORT.md's.
TEST_F(PlanE2E, CapsulePlansRecheckedOnTheRealUr5Meshes) {
  const std::string capsules = SourceDir() + "/tests/data/cells/demo_capsules.yaml";
  int plans = 0, not_free = 0, bad_segments = 0, segments = 0;
  for (int seed : {1, 2, 3}) {
    const std::string task = GenTask(10, seed, "yaml");
    json plan;
    ASSERT_EQ(PlanTask(task, "yaml", &plan, capsules).exit_code, 0);
    for (const auto& p : MeshRecheck(plan, capsules)) ADD_FAILURE() << p;  // free on its own model
    MeshRecheckStats stats;
    const auto problems = MeshRecheckWithRobot(plan, capsules, DemoCell(), {}, &stats);
    for (const auto& p : problems) {
      EXPECT_EQ(p.find("mesh recheck:"), std::string::npos) << p;  // a collision, not an error
      std::printf("seed %d: %s\n", seed, p.c_str());
    }
    ++plans;
    not_free += !problems.empty();
    bad_segments += static_cast<int>(problems.size());
    segments += stats.segments;
  }
  std::printf("capsule plans not free on the real UR5 meshes: %d of %d (%d of %d segments)\n", not_free, plans,
              bad_segments, segments);
  RecordProperty("not_free", not_free);
  EXPECT_GT(not_free, 0) << "the capsules miss the real arm's joint housings; a re-check that finds "
                            "nothing here is blind";
}

TEST_F(PlanE2E, MalformedTaskExitsTwoNamingTheLine) {
  std::string task = GenTask(2, 17, "txt");
  // Drop the last number of line 4 (wp0's put-down pose).
  std::istringstream in(task);
  std::string line, edited;
  for (int n = 1; std::getline(in, line); ++n) {
    if (n == 4) {
      while (!line.empty() && (line.back() == '\t' || line.back() == ' ')) line.pop_back();
      line = line.substr(0, line.find_last_of("\t "));
    }
    edited += line + "\n";
  }
  json plan;
  const RunResult r = PlanTask(edited, "txt", &plan);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("line 4"), std::string::npos) << r.err;
}

}  // namespace
}  // namespace cellplan::e2e
