#pragma once
// Reader for the TSPLIB-style GTSP format of the public GTSP instance library: a TSPLIB header
// (TYPE GTSP or AGTSP, DIMENSION, GTSP_SETS, EDGE_WEIGHT_TYPE, EDGE_WEIGHT_FORMAT), then
// NODE_COORD_SECTION or EDGE_WEIGHT_SECTION and GTSP_SET_SECTION ("set node node ... -1").
// Distances follow TSPLIB exactly: nint for EUC_2D/EUC_3D/MAN_2D/MAX_2D, ceiling for CEIL_2D,
// the pseudo-Euclidean ATT rule and the GEO great-circle rule (degrees.minutes, truncated).
// Header lines are split the way LKH's TSPLIB reader splits them: keyword first (any case), then
// the value, with or without a ':' (or '=') between them, and the rest of the line a remark:
// "TYPE : GTSP", "TYPE  AGTSP" and "TYPE : GTSP (M.~Hofmeister)" all read as the type. Anything
// else (an unknown keyword, a missing or unsupported value) is refused naming "<source>:<line>".
#include <string>

#include "services/sequencing/lib/gtsp_problem.h"

namespace cellplan::sequencing {

// DIMENSION cap: the cost matrix is DIMENSION^2 doubles (200 MB here). Above: RESOURCE_EXHAUSTED.
inline constexpr int kMaxGtspNodes = 5000;

struct GtspFile {
  std::string name;
  std::string type;  // "GTSP" or "AGTSP"
  GtspProblem problem;  // kCycle; node ids are the file's ids minus one
};

// `source` names the text in error fields ("4br17.gtsp:12"). Throws StatusError(INVALID_ARGUMENT).
GtspFile ParseGtsp(const std::string& text, const std::string& source);
// Reads the file; NOT_FOUND if it cannot be opened.
GtspFile ReadGtspFile(const std::string& path);

// TSPLIB distance of two coordinate nodes for an EDGE_WEIGHT_TYPE; throws for unknown types.
double TsplibDistance(const std::string& type, const double* a, const double* b);

}  // namespace cellplan::sequencing
