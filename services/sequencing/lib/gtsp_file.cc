#include "services/sequencing/lib/gtsp_file.h"

#include <cctype>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <vector>

#include "common/status/status.h"

namespace cellplan::sequencing {
namespace {

double Nint(double x) { return static_cast<double>(static_cast<long long>(x + 0.5)); }

// TSPLIB GEO: coordinates are DDD.MM (degrees and minutes), truncated to whole degrees.
double GeoRadians(double x) {
  constexpr double kPi = 3.141592;
  const double deg = static_cast<double>(static_cast<long long>(x));
  const double min = x - deg;
  return kPi * (deg + 5.0 * min / 3.0) / 180.0;
}

std::string Trim(const std::string& s) {
  const size_t a = s.find_first_not_of(" \t\r\n");
  if (a == std::string::npos) return "";
  const size_t b = s.find_last_not_of(" \t\r\n");
  return s.substr(a, b - a + 1);
}

// A header line the way LKH's TSPLIB reader splits it (ReadProblem.c: strtok with the delimiters
// " :=\t..."): the keyword is the first token, case-insensitive; the value is the next token, so a
// colon (or '=') between them is optional ("TYPE  AGTSP") and anything after the value is a
// remark ("TYPE : GTSP (M.~Hofmeister)"). `rest` keeps the whole text after the keyword, for NAME
// and COMMENT.
struct HeaderLine {
  std::string key, value, rest;
};

HeaderLine SplitHeaderLine(const std::string& line) {
  auto delim = [](char c) { return c == ' ' || c == '\t' || c == ':' || c == '=' || c == '\r' || c == '\f' || c == '\v'; };
  HeaderLine h;
  size_t i = 0;
  // A UTF-8 byte order mark is skipped like the reader does.
  if (line.compare(0, 3, "\xef\xbb\xbf") == 0) i = 3;
  while (i < line.size() && delim(line[i])) ++i;
  const size_t k0 = i;
  while (i < line.size() && !delim(line[i])) ++i;
  h.key = line.substr(k0, i - k0);
  for (char& c : h.key) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  while (i < line.size() && delim(line[i])) ++i;
  h.rest = Trim(line.substr(i));
  const size_t v0 = i;
  while (i < line.size() && !delim(line[i])) ++i;
  h.value = line.substr(v0, i - v0);
  // Enumerated values are case-insensitive too (the reader upper-cases TYPE, EDGE_WEIGHT_*).
  for (char& c : h.value) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  return h;
}

// Whitespace tokens with their line numbers, read on demand across lines.
class Tokens {
 public:
  Tokens(const std::vector<std::string>& lines, size_t* line, const std::string& source)
      : lines_(lines), line_(line), source_(source) {}

  bool Next(std::string* tok) {
    while (true) {
      if (in_ >> *tok) return true;
      if (*line_ >= lines_.size()) return false;
      in_.clear();
      in_.str(lines_[*line_]);
      current_ = ++*line_;
    }
  }
  double Number(const std::string& what) {
    std::string tok;
    if (!Next(&tok)) Fail("file ended while reading " + what);
    char* end = nullptr;
    const double v = std::strtod(tok.c_str(), &end);
    if (end == tok.c_str() || *end != '\0') Fail("expected a number for " + what + ", got \"" + tok + "\"");
    if (!std::isfinite(v)) Fail(what + " is not finite");
    return v;
  }
  [[noreturn]] void Fail(const std::string& message) const {
    ThrowInvalidArgument(source_ + ":" + std::to_string(current_), message);
  }
  // Stop reading mid-line: the section ends at the current line.
  void FinishLine() {
    in_.clear();
    in_.str("");
  }

 private:
  const std::vector<std::string>& lines_;
  size_t* line_;
  const std::string& source_;
  std::istringstream in_;
  size_t current_ = 0;
};

}  // namespace

double TsplibDistance(const std::string& type, const double* a, const double* b) {
  const double dx = a[0] - b[0], dy = a[1] - b[1];
  if (type == "EUC_2D") return Nint(std::sqrt(dx * dx + dy * dy));
  if (type == "EUC_3D") {
    const double dz = a[2] - b[2];
    return Nint(std::sqrt(dx * dx + dy * dy + dz * dz));
  }
  if (type == "CEIL_2D") return std::ceil(std::sqrt(dx * dx + dy * dy));
  if (type == "MAN_2D") return Nint(std::abs(dx) + std::abs(dy));
  if (type == "MAX_2D") return std::max(Nint(std::abs(dx)), Nint(std::abs(dy)));
  if (type == "ATT") {
    const double r = std::sqrt((dx * dx + dy * dy) / 10.0);
    const double t = Nint(r);
    return t < r ? t + 1 : t;
  }
  if (type == "GEO") {
    constexpr double kRrr = 6378.388;
    const double lat_a = GeoRadians(a[0]), lon_a = GeoRadians(a[1]);
    const double lat_b = GeoRadians(b[0]), lon_b = GeoRadians(b[1]);
    const double q1 = std::cos(lon_a - lon_b);
    const double q2 = std::cos(lat_a - lat_b);
    const double q3 = std::cos(lat_a + lat_b);
    return static_cast<double>(
        static_cast<long long>(kRrr * std::acos(0.5 * ((1.0 + q1) * q2 - (1.0 - q1) * q3)) + 1.0));
  }
  ThrowInvalidArgument("EDGE_WEIGHT_TYPE", "unsupported type \"" + type + "\"");
}

GtspFile ParseGtsp(const std::string& text, const std::string& source) {
  std::vector<std::string> lines;
  {
    std::istringstream in(text);
    std::string l;
    while (std::getline(in, l)) lines.push_back(l);
  }
  GtspFile out;
  int dim = -1, sets = -1;
  std::string weight_type, weight_format = "FUNCTION";
  std::vector<double> coords;  // 3 per node
  std::vector<double> explicit_weights;
  bool have_coords = false, have_weights = false, have_sets = false;
  std::vector<std::vector<int>> clusters;
  size_t line = 0;
  auto fail_at = [&](size_t ln, const std::string& msg) {
    ThrowInvalidArgument(source + ":" + std::to_string(ln), msg);
  };
  while (line < lines.size()) {
    const size_t ln = ++line;  // 1-based number of the line being read
    const HeaderLine h = SplitHeaderLine(lines[ln - 1]);
    if (h.key.empty()) continue;
    const std::string& key = h.key;
    const std::string& value = h.value;
    if (key == "EOF") break;
    if (key == "NAME") {
      out.name = h.rest;
    } else if (key == "TYPE") {
      if (value.empty()) fail_at(ln, "TYPE needs a value");
      if (value != "GTSP" && value != "AGTSP" && value != "TSP" && value != "ATSP") {
        fail_at(ln, "TYPE must be GTSP or AGTSP, got \"" + value + "\"");
      }
      out.type = value;
    } else if (key == "COMMENT" || key == "DISPLAY_DATA_TYPE" || key == "NODE_COORD_TYPE") {
    } else if (key == "DIMENSION" || key == "GTSP_SETS") {
      char* end = nullptr;
      const long v = std::strtol(value.c_str(), &end, 10);
      if (end == value.c_str() || *end != '\0' || v <= 0) {
        fail_at(ln, key + " must be a positive integer, got \"" + value + "\"");
      }
      if (v > kMaxGtspNodes) {
        // The cost matrix is DIMENSION^2 doubles.
        throw StatusError(Status{StatusCode::kResourceExhausted,
                                 key + " " + value + " is above the reader's cap of " +
                                     std::to_string(kMaxGtspNodes) + " nodes",
                                 source + ":" + std::to_string(ln)});
      }
      (key == "DIMENSION" ? dim : sets) = static_cast<int>(v);
    } else if (key == "EDGE_WEIGHT_TYPE") {
      if (value.empty()) fail_at(ln, "EDGE_WEIGHT_TYPE needs a value");
      weight_type = value;
    } else if (key == "EDGE_WEIGHT_FORMAT") {
      if (value.empty()) fail_at(ln, "EDGE_WEIGHT_FORMAT needs a value");
      weight_format = value;
    } else if (key == "NODE_COORD_SECTION") {
      if (dim <= 0) fail_at(ln, "NODE_COORD_SECTION before DIMENSION");
      const int per = weight_type == "EUC_3D" ? 3 : 2;
      coords.assign(static_cast<size_t>(dim) * 3, 0.0);
      std::vector<uint8_t> seen(dim, 0);
      Tokens t(lines, &line, source);
      for (int k = 0; k < dim; ++k) {
        const double id = t.Number("node id");
        if (id != std::floor(id) || id < 1 || id > dim) t.Fail("node id out of range 1.." + std::to_string(dim));
        const int v = static_cast<int>(id) - 1;
        if (seen[v]) t.Fail("node " + std::to_string(v + 1) + " listed twice");
        seen[v] = 1;
        for (int c = 0; c < per; ++c) coords[static_cast<size_t>(v) * 3 + c] = t.Number("coordinate");
      }
      have_coords = true;
    } else if (key == "EDGE_WEIGHT_SECTION") {
      if (dim <= 0) fail_at(ln, "EDGE_WEIGHT_SECTION before DIMENSION");
      const size_t n = dim;
      size_t count = 0;
      const std::string& f = weight_format;
      if (f == "FULL_MATRIX") count = n * n;
      else if (f == "UPPER_ROW" || f == "LOWER_COL" || f == "LOWER_ROW" || f == "UPPER_COL") count = n * (n - 1) / 2;
      else if (f == "UPPER_DIAG_ROW" || f == "LOWER_DIAG_COL" || f == "LOWER_DIAG_ROW" || f == "UPPER_DIAG_COL") count = n * (n + 1) / 2;
      else fail_at(ln, "unsupported EDGE_WEIGHT_FORMAT \"" + f + "\"");
      explicit_weights.resize(count);
      Tokens t(lines, &line, source);
      for (size_t k = 0; k < count; ++k) explicit_weights[k] = t.Number("edge weight " + std::to_string(k + 1));
      have_weights = true;
    } else if (key == "GTSP_SET_SECTION") {
      if (dim <= 0 || sets <= 0) fail_at(ln, "GTSP_SET_SECTION before DIMENSION and GTSP_SETS");
      clusters.assign(sets, {});
      std::vector<int> owner(dim, 0);
      Tokens t(lines, &line, source);
      for (int s = 0; s < sets; ++s) {
        const double id = t.Number("set id");
        if (id != std::floor(id) || id < 1 || id > sets) t.Fail("set id out of range 1.." + std::to_string(sets));
        const int k = static_cast<int>(id) - 1;
        if (!clusters[k].empty()) t.Fail("set " + std::to_string(k + 1) + " listed twice");
        while (true) {
          const double v = t.Number("node of set " + std::to_string(k + 1));
          if (v == -1) break;
          if (v != std::floor(v) || v < 1 || v > dim) t.Fail("node " + std::to_string(v) + " out of range 1.." + std::to_string(dim));
          const int node = static_cast<int>(v);
          if (owner[node - 1]) t.Fail("node " + std::to_string(node) + " is also in set " + std::to_string(owner[node - 1]));
          owner[node - 1] = k + 1;
          clusters[k].push_back(node - 1);
        }
        if (clusters[k].empty()) t.Fail("set " + std::to_string(k + 1) + " has no nodes");
      }
      have_sets = true;
    } else if (key == "DISPLAY_DATA_SECTION" || key == "FIXED_EDGES_SECTION") {
      // Not needed; skip lines until the next keyword.
      while (line < lines.size()) {
        const std::string l = Trim(lines[line]);
        if (!l.empty() && (std::isalpha(static_cast<unsigned char>(l[0])))) break;
        ++line;
      }
    } else {
      fail_at(ln, "unknown keyword \"" + key + "\"");
    }
  }
  const std::string end_field = source + ":" + std::to_string(lines.size());
  if (dim <= 0) ThrowInvalidArgument(end_field, "DIMENSION missing");
  if (sets <= 0) ThrowInvalidArgument(end_field, "GTSP_SETS missing");
  if (!have_sets) ThrowInvalidArgument(end_field, "GTSP_SET_SECTION missing");
  GtspProblem& p = out.problem;
  p.kind = TourKind::kCycle;
  p.num_nodes = dim;
  p.clusters = std::move(clusters);
  p.cost.assign(static_cast<size_t>(dim) * dim, 0.0);
  const size_t n = dim;
  if (weight_type == "EXPLICIT") {
    if (!have_weights) ThrowInvalidArgument(end_field, "EDGE_WEIGHT_SECTION missing");
    const std::string& f = weight_format;
    auto set = [&](size_t i, size_t j, double w) {
      p.cost[i * n + j] = w;
      p.cost[j * n + i] = w;
    };
    size_t k = 0;
    if (f == "FULL_MATRIX") {
      p.cost = explicit_weights;
    } else if (f == "UPPER_ROW" || f == "LOWER_COL") {
      for (size_t i = 0; i < n; ++i)
        for (size_t j = i + 1; j < n; ++j) set(i, j, explicit_weights[k++]);
    } else if (f == "LOWER_ROW" || f == "UPPER_COL") {
      for (size_t i = 0; i < n; ++i)
        for (size_t j = 0; j < i; ++j) set(i, j, explicit_weights[k++]);
    } else if (f == "UPPER_DIAG_ROW" || f == "LOWER_DIAG_COL") {
      for (size_t i = 0; i < n; ++i)
        for (size_t j = i; j < n; ++j) set(i, j, explicit_weights[k++]);
    } else {  // LOWER_DIAG_ROW, UPPER_DIAG_COL
      for (size_t i = 0; i < n; ++i)
        for (size_t j = 0; j <= i; ++j) set(i, j, explicit_weights[k++]);
    }
  } else if (weight_type.empty()) {
    ThrowInvalidArgument(end_field, "EDGE_WEIGHT_TYPE missing");
  } else {
    if (!have_coords) ThrowInvalidArgument(end_field, "NODE_COORD_SECTION missing");
    TsplibDistance(weight_type, &coords[0], &coords[0]);  // rejects unknown types early
    for (size_t i = 0; i < n; ++i)
      for (size_t j = 0; j < n; ++j)
        p.cost[i * n + j] = i == j ? 0 : TsplibDistance(weight_type, &coords[i * 3], &coords[j * 3]);
  }
  for (size_t i = 0; i < n * n; ++i) {
    if (p.cost[i] < 0) {
      ThrowInvalidArgument(source, "edge weight " + std::to_string(i / n + 1) + " -> " +
                                       std::to_string(i % n + 1) + " is negative");
    }
  }
  ValidateGtspProblem(p);
  return out;
}

GtspFile ReadGtspFile(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw StatusError(Status{StatusCode::kNotFound, "cannot open file", path});
  std::stringstream ss;
  ss << in.rdbuf();
  std::string source = path;
  const size_t slash = source.find_last_of('/');
  if (slash != std::string::npos) source = source.substr(slash + 1);
  return ParseGtsp(ss.str(), source);
}

}  // namespace cellplan::sequencing
