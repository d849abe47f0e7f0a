// The TSPLIB-style GTSP reader and the generic GTSP mode.
#include <gtest/gtest.h>

#include <string>

#include "common/status/status.h"
#include "services/sequencing/lib/gtsp_file.h"
#include "services/sequencing/lib/gtsp_solver.h"

namespace cellplan::sequencing {
namespace {

const std::string kLib = std::string(CELLPLAN_SOURCE_DIR) + "/tests/data/gtsplib/";

// Corner points of a 3 x 4 rectangle plus (1, 1).
const char* kSmall = R"(NAME : small
TYPE : GTSP
DIMENSION : 5
GTSP_SETS : 3
EDGE_WEIGHT_TYPE : EUC_2D
NODE_COORD_SECTION
1 0 0
2 3 0
3 3 4
4 0 4
5 1 1
GTSP_SET_SECTION
1 1 5 -1
2 2
 -1
3 3 4 -1
EOF
)";

TEST(GtspFile, ParsesSmallHandmadeFile) {
  const GtspFile f = ParseGtsp(kSmall, "small.gtsp");
  EXPECT_EQ(f.name, "small");
  EXPECT_EQ(f.problem.num_nodes, 5);
  ASSERT_EQ(f.problem.clusters.size(), 3u);
  EXPECT_EQ(f.problem.clusters[0], (std::vector<int>{0, 4}));
  EXPECT_EQ(f.problem.clusters[1], (std::vector<int>{1}));
  EXPECT_EQ(f.problem.Cost(0, 2), 5);
  EXPECT_EQ(f.problem.Cost(0, 4), 1);  // nint(1.414)
  EXPECT_EQ(f.problem.Cost(4, 2), 4);  // nint(3.606)
  SolveOptions o;
  o.solver = SolverChoice::kExact;
  const GtspSolution s = SolveGtsp(f.problem, o);
  double best = 1e9;
  for (int a : {0, 4})
    for (int c : {2, 3})
      best = std::min(best, f.problem.Cost(a, 1) + f.problem.Cost(1, c) + f.problem.Cost(c, a));
  EXPECT_EQ(s.cost, best);
  EXPECT_EQ(s.cost, 10);  // (1,1) -> (3,0) -> (3,4) -> (1,1): 2 + 4 + 4
  EXPECT_TRUE(s.proven_optimal);
}

TEST(GtspFile, ExplicitFormatsAgree) {
  // The same symmetric 3x3 matrix in four layouts.
  const std::string head = "TYPE : GTSP\nDIMENSION : 3\nGTSP_SETS : 3\nEDGE_WEIGHT_TYPE : EXPLICIT\n";
  const std::string sets = "GTSP_SET_SECTION\n1 1 -1\n2 2 -1\n3 3 -1\nEOF\n";
  const GtspFile full = ParseGtsp(head + "EDGE_WEIGHT_FORMAT : FULL_MATRIX\nEDGE_WEIGHT_SECTION\n0 7 9\n7 0 4\n9 4 0\n" + sets, "a");
  const GtspFile upper = ParseGtsp(head + "EDGE_WEIGHT_FORMAT : UPPER_ROW\nEDGE_WEIGHT_SECTION\n7 9\n4\n" + sets, "b");
  const GtspFile lower = ParseGtsp(head + "EDGE_WEIGHT_FORMAT : LOWER_DIAG_ROW\nEDGE_WEIGHT_SECTION\n0 7 0 9 4 0\n" + sets, "c");
  const GtspFile udr = ParseGtsp(head + "EDGE_WEIGHT_FORMAT : UPPER_DIAG_ROW\nEDGE_WEIGHT_SECTION\n0 7 9 0 4 0\n" + sets, "d");
  EXPECT_EQ(full.problem.cost, upper.problem.cost);
  EXPECT_EQ(full.problem.cost, lower.problem.cost);
  EXPECT_EQ(full.problem.cost, udr.problem.cost);
  EXPECT_EQ(full.problem.Cost(0, 2), 9);
}

TEST(GtspFile, TsplibDistanceRules) {
  const double a[3] = {0, 0, 0}, b[3] = {10, 10, 0};
  EXPECT_EQ(TsplibDistance("EUC_2D", a, b), 14);  // 14.14
  EXPECT_EQ(TsplibDistance("CEIL_2D", a, b), 15);
  EXPECT_EQ(TsplibDistance("MAN_2D", a, b), 20);
  EXPECT_EQ(TsplibDistance("MAX_2D", a, b), 10);
  EXPECT_EQ(TsplibDistance("ATT", a, b), 5);  // sqrt(20) = 4.47 -> nint 4 < 4.47 -> 5
  // GEO: 16.47 is 16 deg 47 min; TSPLIB's burma14 table has 153 between nodes 1 and 2.
  const double n1[3] = {16.47, 96.10, 0}, n2[3] = {16.47, 94.44, 0};
  EXPECT_EQ(TsplibDistance("GEO", n1, n2), 153);
  try {
    TsplibDistance("XRAY1", a, b);
    FAIL();
  } catch (const StatusError& e) {
    EXPECT_EQ(e.status().field, "EDGE_WEIGHT_TYPE");
  }
}

TEST(GtspFile, LibraryInstancesReachKnownOptimum) {
  struct Known {
    const char* name;
    double optimum;
  };
  for (const Known k : {Known{"3burma14", 1805}, Known{"4br17", 31}}) {
    const GtspFile f = ReadGtspFile(kLib + k.name + ".gtsp");
    SolveOptions exact;
    exact.solver = SolverChoice::kExact;
    const GtspSolution e = SolveGtsp(f.problem, exact);
    EXPECT_EQ(e.cost, k.optimum) << k.name;
    EXPECT_TRUE(e.proven_optimal);
    EXPECT_EQ(e.tour.size(), f.problem.clusters.size());
    EXPECT_EQ(TourCost(f.problem, e.tour), e.cost);
    SolveOptions heur;
    heur.solver = SolverChoice::kHeuristic;
    heur.max_iterations = 200;
    EXPECT_EQ(SolveGtsp(f.problem, heur).cost, k.optimum) << k.name;
  }
}

TEST(GtspFile, HeaderLinesAsLkhReadsThem) {
  // The same small instance with the header written three ways the reference reader accepts:
  // keyword and value without a colon, a remark after the value, lower-case keywords and '='.
  const std::string body = "GTSP_SET_SECTION\n1 1 -1\n2 2 -1\n3 3 -1\nEOF\n";
  const std::string weights = "EDGE_WEIGHT_SECTION\n0 7 9\n7 0 4\n9 4 0\n";
  const GtspFile colon = ParseGtsp("NAME : m\nTYPE : AGTSP\nDIMENSION : 3\nGTSP_SETS : 3\n"
                                   "EDGE_WEIGHT_TYPE : EXPLICIT\nEDGE_WEIGHT_FORMAT : FULL_MATRIX\n" +
                                       weights + body, "colon.gtsp");
  const GtspFile no_colon = ParseGtsp("NAME m\nTYPE  AGTSP\nDIMENSION 3\nGTSP_SETS\t3\n"
                                      "EDGE_WEIGHT_TYPE EXPLICIT\nEDGE_WEIGHT_FORMAT FULL_MATRIX\n" +
                                          weights + body, "no-colon.gtsp");
  const GtspFile remark = ParseGtsp("NAME : m\nTYPE : GTSP (M.~Hofmeister)\nDIMENSION : 3 nodes\n"
                                    "GTSP_SETS : 3\nedge_weight_type = explicit\n"
                                    "EDGE_WEIGHT_FORMAT: FULL_MATRIX\n" + weights + body, "remark.gtsp");
  EXPECT_EQ(no_colon.type, "AGTSP");
  EXPECT_EQ(remark.type, "GTSP");
  EXPECT_EQ(no_colon.name, "m");
  EXPECT_EQ(colon.problem.cost, no_colon.problem.cost);
  EXPECT_EQ(colon.problem.cost, remark.problem.cost);
  EXPECT_EQ(colon.problem.clusters, remark.problem.clusters);
  EXPECT_EQ(remark.problem.Cost(0, 2), 9);
}

TEST(GtspFile, OversizedDimensionIsResourceExhausted) {
  try {
    ParseGtsp("TYPE : GTSP\nDIMENSION : 1000000\n", "big.gtsp");
    FAIL();
  } catch (const StatusError& e) {
    EXPECT_EQ(e.status().code, StatusCode::kResourceExhausted);
    EXPECT_EQ(e.status().field, "big.gtsp:2");
    EXPECT_NE(e.status().message.find("5000"), std::string::npos) << e.what();
  }
}

void ExpectBadFile(const std::string& text, const std::string& field, const std::string& words) {
  try {
    ParseGtsp(text, "bad.gtsp");
    ADD_FAILURE() << "no error for:\n" << text;
  } catch (const StatusError& e) {
    EXPECT_EQ(e.status().code, StatusCode::kInvalidArgument);
    EXPECT_EQ(e.status().field, field) << e.what();
    EXPECT_NE(e.status().message.find(words), std::string::npos) << e.what();
  }
}

TEST(GtspFile, BadFilesNameTheLine) {
  const std::string head = "TYPE : GTSP\nDIMENSION : 2\nGTSP_SETS : 2\nEDGE_WEIGHT_TYPE : EUC_2D\n";
  ExpectBadFile(head + "NODE_COORD_SECTION\n1 0 0\n2 x 1\n", "bad.gtsp:7", "expected a number");
  ExpectBadFile(head + "NODE_COORD_SECTION\n1 0 0\n2 1 1\nGTSP_SET_SECTION\n1 1 -1\n2 1 -1\n", "bad.gtsp:10", "also in set 1");
  ExpectBadFile(head + "NODE_COORD_SECTION\n1 0 0\n2 1 1\nGTSP_SET_SECTION\n1 1 -1\n2 3 -1\n", "bad.gtsp:10", "out of range");
  ExpectBadFile("TYPE : GTSP\nDIMENSION : two\n", "bad.gtsp:2", "positive integer");
  ExpectBadFile("TYPE : GTSP\nFOO : 1\n", "bad.gtsp:2", "unknown keyword");
  ExpectBadFile("TYPE : GTSP\nFOO 1\n", "bad.gtsp:2", "unknown keyword");
  ExpectBadFile("TYPE\n", "bad.gtsp:1", "TYPE needs a value");
  ExpectBadFile("NAME : x\nTYPE  CVRP\n", "bad.gtsp:2", "TYPE must be GTSP");
  ExpectBadFile("TYPE : GTSP\nDIMENSION : -3 (nodes)\n", "bad.gtsp:2", "positive integer");
  ExpectBadFile(head + "NODE_COORD_SECTION\n1 0 0\n2 1 1\n", "bad.gtsp:7", "GTSP_SET_SECTION missing");
  ExpectBadFile(head + "NODE_COORD_SECTION\n1 0 0\n", "bad.gtsp:6", "file ended");
}

TEST(GtspFile, MissingFileIsNotFound) {
  try {
    ReadGtspFile(std::string(CELLPLAN_SOURCE_DIR) + "/tests/no-such-folder/x.gtsp");
    FAIL();
  } catch (const StatusError& e) {
    EXPECT_EQ(e.status().code, StatusCode::kNotFound);
  }
}

}  // namespace
}  // namespace cellplan::sequencing
