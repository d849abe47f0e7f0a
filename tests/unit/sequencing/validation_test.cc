// Bad sequencing input: INVALID_ARGUMENT naming the field, from the library, the JSON reader and
// the proto handler.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <cmath>
#include <functional>
#include <string>

#include "common/status/status.h"
#include "services/sequencing/lib/instance_json.h"
#include "services/sequencing/lib/random_instance.h"
#include "services/sequencing/lib/sequencing_service.h"
#include "services/sequencing/lib/sequencing_solver.h"

namespace cellplan::sequencing {
namespace {

SequencingProblem Valid() { return MakeRandomInstance(Ur5LikeSpec(3, 2, 9)); }

void ExpectInvalid(const std::function<void(SequencingProblem&)>& edit, const std::string& field,
                   const std::string& words) {
  SequencingProblem p = Valid();
  edit(p);
  try {
    SolveSequencing(p, SolveOptions{});
    ADD_FAILURE() << "no error; expected " << field;
  } catch (const StatusError& e) {
    EXPECT_EQ(e.status().code, StatusCode::kInvalidArgument) << e.what();
    EXPECT_EQ(e.status().field, field) << e.what();
    EXPECT_NE(e.status().message.find(words), std::string::npos) << e.what();
  }
}

TEST(Validation, ArcCostsNameTheField) {
  using K = SeqNodeRef::Kind;
  ExpectInvalid([](auto& p) { p.arc_costs.push_back({{K::kStart, "", 0}, {K::kGrasp, "w1", 0}, -1.0}); },
                "arc_costs[0].time_s", "finite");
  ExpectInvalid([](auto& p) { p.arc_costs.push_back({{K::kStart, "", 0}, {K::kGrasp, "nope", 0}, 1.0}); },
                "arc_costs[0].to.workpiece", "unknown workpiece");
  ExpectInvalid([](auto& p) { p.arc_costs.push_back({{K::kGrasp, "w0", 0}, {K::kPutaway, "w1", 0}, 1.0}); },
                "arc_costs[0]", "not a move");
}

TEST(Validation, NamesTheField) {
  ExpectInvalid([](auto& p) { p.workpieces[2].grasp.clear(); }, "workpieces[2].grasp", "no candidate configuration");
  ExpectInvalid([](auto& p) { p.workpieces[1].putaway.clear(); }, "workpieces[1].putaway", "no candidate configuration");
  ExpectInvalid([](auto& p) { p.workpieces[1].id = "w0"; }, "workpieces[1].id", "duplicate");
  ExpectInvalid([](auto& p) { p.workpieces[0].id = ""; }, "workpieces[0].id", "empty");
  ExpectInvalid([](auto& p) { p.workpieces[1].grasp[1].pop_back(); }, "workpieces[1].grasp[1]", "has 5 joints, expected 6");
  ExpectInvalid([](auto& p) { p.workpieces[0].putaway[0][3] = NAN; }, "workpieces[0].putaway[0][3]", "NaN");
  ExpectInvalid([](auto& p) { p.end.push_back(0); }, "end", "has 7 joints");
  ExpectInvalid([](auto& p) { p.start.clear(); }, "start", "no joint values");
  ExpectInvalid([](auto& p) { p.v_max[4] = 0; }, "v_max[4]", "positive");
  ExpectInvalid([](auto& p) { p.a_max[0] = -1; }, "a_max[0]", "positive");
  ExpectInvalid([](auto& p) { p.a_max[1] = NAN; }, "a_max[1]", "NaN");
  ExpectInvalid([](auto& p) { p.v_max.pop_back(); }, "v_max", "one per joint");
  ExpectInvalid([](auto& p) { p.grasp_dwell_s = -0.1; }, "grasp_dwell_s", ">= 0");
  ExpectInvalid([](auto& p) { p.precedence = {{"w0", "nope"}}; }, "precedence[0].after", "unknown workpiece id \"nope\"");
  ExpectInvalid([](auto& p) { p.precedence = {{"x", "w0"}}; }, "precedence[0].before", "unknown workpiece id");
  ExpectInvalid([](auto& p) { p.precedence = {{"w0", "w1"}, {"w1", "w2"}, {"w2", "w0"}}; }, "precedence",
                "cycle w0 -> w1 -> w2 -> w0");
  ExpectInvalid([](auto& p) { p.precedence = {{"w1", "w1"}}; }, "precedence", "cycle w1 -> w1");
  using K = SeqNodeRef::Kind;
  ExpectInvalid([](auto& p) { p.forbidden = {{{K::kGrasp, "w0", 5}, {K::kPutaway, "w0", 0}}}; },
                "forbidden[0].from.candidate", "out of range");
  ExpectInvalid([](auto& p) { p.forbidden = {{{K::kGrasp, "zz", 0}, {K::kPutaway, "w0", 0}}}; },
                "forbidden[0].from.workpiece", "unknown workpiece id");
  ExpectInvalid([](auto& p) { p.forbidden = {{{K::kGrasp, "w0", 0}, {K::kGrasp, "w1", 0}}}; },
                "forbidden[0]", "not a move");
  ExpectInvalid([](auto& p) { p.forbidden = {{{K::kGrasp, "w0", 0}, {K::kPutaway, "w1", 0}}}; },
                "forbidden[0]", "not a move");
}

TEST(Validation, AllMovesForbiddenIsFailedPrecondition) {
  SequencingProblem p = Valid();
  using K = SeqNodeRef::Kind;
  for (const auto& w : p.workpieces)
    for (int g = 0; g < static_cast<int>(w.grasp.size()); ++g) p.forbidden.push_back({{K::kStart, "", 0}, {K::kGrasp, w.id, g}});
  for (SolverChoice c : {SolverChoice::kExact, SolverChoice::kHeuristic}) {
    SolveOptions o;
    o.solver = c;
    o.max_iterations = 20;
    try {
      SolveSequencing(p, o);
      ADD_FAILURE();
    } catch (const StatusError& e) {
      EXPECT_EQ(e.status().code, StatusCode::kFailedPrecondition);
      EXPECT_EQ(e.status().field, "forbidden");
    }
  }
}

const char* kJson = R"({
  "start": [0, 0, 0, 0, 0, 0], "end": [0.1, 0, 0, 0, 0, 0],
  "v_max": 3.14159, "a_max": [3, 3, 3, 3, 3, 3], "dwell_s": 0.5,
  "workpieces": [
    {"id": "a", "grasp": [[1, 0, 0, 0, 0, 0], [-1, 0, 0, 0, 0, 0]], "putaway": [[2, 0, 0, 0, 0, 0]]},
    {"id": "b", "grasp": [[0, 1, 0, 0, 0, 0]], "putaway": [[0, 2, 0, 0, 0, 0], [0, -2, 0, 0, 0, 0]]}
  ],
  "precedence": [["b", "a"]]
})";

TEST(InstanceJson, ParsesAndSolves) {
  SolveOptions o;
  const SequencingProblem p = ParseInstanceJson(kJson, &o);
  ASSERT_EQ(p.workpieces.size(), 2u);
  EXPECT_EQ(p.v_max.size(), 6u);
  EXPECT_EQ(p.grasp_dwell_s, 0.5);
  EXPECT_EQ(p.putaway_dwell_s, 0.5);
  const SequencingSolution s = SolveSequencing(p, o);
  EXPECT_EQ(s.order_ids, (std::vector<std::string>{"b", "a"}));
  EXPECT_TRUE(s.proven_optimal);
  const auto j = SolutionToJson(s);
  EXPECT_EQ(j["order"][0], "b");
  EXPECT_TRUE(j.contains("motion_time_s"));
  EXPECT_TRUE(j.contains("solve_ms"));
  EXPECT_EQ(j["grasp_index"].size(), 2u);
}

void ExpectBadJson(const std::string& text, const std::string& field) {
  try {
    ParseInstanceJson(text, nullptr);
    ADD_FAILURE() << "no error; expected " << field;
  } catch (const StatusError& e) {
    EXPECT_EQ(e.status().code, StatusCode::kInvalidArgument);
    EXPECT_EQ(e.status().field, field) << e.what();
  }
}

TEST(InstanceJson, BadFieldsAreNamed) {
  const std::string good = kJson;
  auto with = [&](const std::string& from, const std::string& to) {
    std::string s = good;
    s.replace(s.find(from), from.size(), to);
    return s;
  };
  ExpectBadJson("{", "json");
  ExpectBadJson("[]", "json");
  ExpectBadJson(with("\"start\": [0, 0, 0, 0, 0, 0], ", ""), "start");
  ExpectBadJson(with("[[1, 0, 0, 0, 0, 0], [-1", "[[1, \"x\", 0, 0, 0, 0], [-1"), "workpieces[0].grasp[0][1]");
  ExpectBadJson(with("[[2, 0, 0, 0, 0, 0]]", "[]"), "workpieces[0].putaway");
  ExpectBadJson(with("[[\"b\", \"a\"]]", "[[\"b\", \"q\"]]"), "precedence[0].after");
  ExpectBadJson(with("\"v_max\": 3.14159", "\"v_max\": 0"), "v_max[0]");
}

TEST(SequenceHandler, AnswersAndReportsErrors) {
  const SequencingProblem p = Valid();
  cellplan::v1::SequenceRequest req;
  auto set_q = [](cellplan::v1::JointConfig* jc, const Config& q) {
    for (double x : q) jc->add_q(x);
  };
  set_q(req.mutable_start(), p.start);
  set_q(req.mutable_end(), p.end);
  for (double v : p.v_max) req.add_v_max(v);
  for (double a : p.a_max) req.add_a_max(a);
  for (const auto& w : p.workpieces) {
    auto* pw = req.add_workpieces();
    pw->set_id(w.id);
    for (const auto& q : w.grasp) set_q(pw->add_grasp(), q);
    for (const auto& q : w.putaway) set_q(pw->add_putaway(), q);
  }
  auto* pr = req.add_precedence();
  pr->set_before("w2");
  pr->set_after("w0");
  cellplan::v1::SequenceResponse resp;
  ASSERT_TRUE(HandleSequence(req, &resp).ok());
  EXPECT_EQ(resp.order_size(), 3);
  EXPECT_TRUE(resp.proven_optimal());
  EXPECT_EQ(resp.stats().solver(), "exact-dp");
  SequencingProblem with_prec = p;
  with_prec.precedence = {{"w2", "w0"}};
  SolveOptions exact;
  EXPECT_NEAR(resp.motion_time_s(), SolveSequencing(with_prec, exact).motion_time_s, 1e-12);

  req.mutable_workpieces(1)->clear_grasp();
  const Status bad = HandleSequence(req, &resp);
  EXPECT_EQ(bad.code, StatusCode::kInvalidArgument);
  EXPECT_EQ(bad.field, "workpieces[1].grasp");
}

}  // namespace
}  // namespace cellplan::sequencing
