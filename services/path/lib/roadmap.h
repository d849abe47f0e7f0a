#pragma once
// A sparse probabilistic roadmap with lazy edge checks (LazyPRM-like) over joint space, built once
// per (cell, context), queried concurrently, persisted to a file.
//
// Build: phase 1 samples collision-free nodes (uniform, Gaussian near obstacle surfaces for the
// narrow passages, and perturbations of given task-like seed configurations) and links each to its
// k nearest neighbours without checking the edges; the roadmap is usable right away. Phase 2 checks
// every edge densely in the background; queries check the edges they use if phase 2 has not yet.
// Edge states are atomics, so queries and the validator share them safely.
//
// Query: start and goal are linked to their k nearest nodes by unchecked edges, then lazy A*
// (shortest path with the edges known invalid removed; check its unknown edges; repeat). The answer
// is the shortest path of valid edges whatever phase 2 has got to, so it is deterministic.
#include <atomic>
#include <chrono>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "services/path/lib/dense_validator.h"
#include "services/path/lib/planning_space.h"

namespace cellplan::path {

struct RoadmapOptions {
  int num_nodes = 1500;
  int k_neighbors = 10;
  int query_neighbors = 15;  // roadmap nodes start and goal are linked to
  uint64_t seed = 1;
  double gaussian_fraction = 0.3;  // share of nodes from Gaussian (obstacle-surface) sampling
  double gaussian_sigma = 0.15;    // rad
  double seed_fraction = 0.3;      // share of nodes perturbed from `seeds` (when there are seeds)
  double seed_sigma = 0.25;        // rad
  std::vector<Joints> seeds;       // task-like configurations, e.g. top-down IK above obstacle tops
  DenseCheckOptions dense;

  // Identifies what the options produce; stored in the cache file so changed options rebuild.
  uint64_t Fingerprint() const;
};

enum class RoadmapQueryStatus { kFound, kDisconnected, kTimeout };

struct RoadmapQueryResult {
  RoadmapQueryStatus status = RoadmapQueryStatus::kDisconnected;
  // With kDisconnected: start or goal has no free straight move to any of its nearest nodes (or
  // the roadmap is empty), so the roadmap says nothing about the free space between them.
  bool endpoint_unlinked = false;
  std::vector<Joints> path;  // start ... goal, when found
  int edges_checked = 0;
  int searches = 0;
};

// Locate's edge check: 2 deg and 20 mm steps, a quarter of the planner's samples. A label is
// advice for the caller's choice of moves; the planner still checks every move it returns.
inline constexpr DenseCheckOptions kLocateCheck{2.0 * M_PI / 180, 0.02};

// Where a configuration joins the roadmap (Roadmap::Locate).
enum class LocateStatus {
  kLocated,       // a free straight move reaches a node of `component`
  kNotReachable,  // no free straight move to any of the query_neighbors nearest nodes
  kNotComplete,   // some edge is still unchecked, so components are not known yet
};

struct RoadmapLocation {
  LocateStatus status = LocateStatus::kNotComplete;
  uint32_t component = 0;       // 1 = the largest component, 2 the next, ...; 0 unless located
  uint32_t component_size = 0;  // its nodes
  int edges_checked = 0;
};

struct RoadmapStats {
  uint32_t nodes = 0;
  uint32_t edges = 0;  // not known invalid
  uint32_t edges_unknown = 0;
  uint32_t edges_invalid = 0;
  uint32_t components = 0;  // over the nodes, linking by edges not known invalid
  uint32_t largest_component = 0;
};

// What the cache file header must match.
struct RoadmapKey {
  std::string cell_hash;
  std::string context;
  uint64_t options_fingerprint = 0;
};

// A query's world beyond the static cell the roadmap was built for (issue #15: present workpieces,
// contact rules; services/path QueryWorld). `ends` checks the links from start and goal (the
// query's whole world); `extra` only what the static cell lacks. Roadmap edges keep their shared
// static state and are re-validated against `extra` lazily, per query, never written back: one
// plan's workpieces do not change the cached roadmap.
struct RoadmapOverlay {
  const PlanningSpace* ends = nullptr;
  const PlanningSpace* extra = nullptr;
};

class Roadmap {
 public:
  ~Roadmap();
  // Phase 1. Returns null if `stop` was raised.
  static std::unique_ptr<Roadmap> Sample(const PlanningSpace& space, const RoadmapOptions& options,
                                         const std::atomic<bool>* stop = nullptr);
  // Phase 2: checks every unknown edge; returns false if stopped before the end.
  bool ValidateAllEdges(const PlanningSpace& space, const std::atomic<bool>* stop = nullptr);

  // `space`: the static one the roadmap was built for; `overlay` (optional): the query's world.
  RoadmapQueryResult Query(const PlanningSpace& space, const Joints& start, const Joints& goal,
                           std::chrono::steady_clock::time_point deadline,
                           const RoadmapOverlay* overlay = nullptr) const;

  // The component of the nearest node (of the query_neighbors nearest) that a free straight move
  // from `q` reaches. Once every edge is checked, two configurations located in different
  // components have no roadmap path between them; callers use this to avoid asking for moves the
  // planner would spend its whole budget on. `q` must be collision-free and within limits.
  // `check` is the edge check from q; a coarser one than the planner's is enough for a label.
  RoadmapLocation Locate(const PlanningSpace& space, const Joints& q,
                         const DenseCheckOptions& check = kLocateCheck) const;
  bool Complete() const { return labelled_.load(std::memory_order_acquire); }
  // Once Complete(): the number of components (no union-find pass, unlike Stats()).
  uint32_t ComponentCount() const {
    return Complete() ? static_cast<uint32_t>(component_size_.size() - 1) : 0;
  }

  // For move estimates (MoveEstimator), once Complete(). Links: the nodes among the
  // query_neighbors nearest that a free straight move from q reaches (`check`), at most
  // `max_links`, each with the move's cruise time (max over joints of travel / v_max).
  std::vector<std::pair<uint32_t, double>> Links(const PlanningSpace& space, const Joints& q,
                                                 int max_links,
                                                 const DenseCheckOptions& check = kLocateCheck) const;
  // Shortest cruise time over valid edges from `sources` (node, initial time) to every node
  // (Dijkstra; infinity where not reached).
  std::vector<double> CruiseTimesFrom(const PlanningSpace& space,
                                      const std::vector<std::pair<uint32_t, double>>& sources) const;

  RoadmapStats Stats() const;
  const std::vector<Joints>& nodes() const { return nodes_; }

  // Own binary format: magic, version, key, nodes, edges with their states, FNV-1a checksum of
  // all that. Written to a temporary file then renamed. Returns false (and why) on I/O failure.
  bool Save(const std::string& file, const RoadmapKey& key, std::string* why) const;
  // Null (and why) when the file is missing, of another version or key, truncated or corrupt.
  static std::unique_ptr<Roadmap> Load(const std::string& file, const RoadmapKey& key,
                                       const RoadmapOptions& options, std::string* why);

 private:
  struct Edge {
    uint32_t u, v;
    double cost;
  };
  enum EdgeState : uint8_t { kUnknown = 0, kValid = 1, kInvalid = 2 };
  Roadmap() = default;
  void BuildAdjacency();
  // Union-find over the valid edges; ids by decreasing size (ties: lowest node first). Called
  // once every edge state is known, before Complete() turns true.
  void LabelComponents();

  RoadmapOptions options_;
  std::vector<Joints> nodes_;
  std::vector<Edge> edges_;
  std::unique_ptr<std::atomic<uint8_t>[]> state_;
  std::vector<std::vector<uint32_t>> adjacency_;  // edge ids per node
  std::vector<uint32_t> component_;       // per node, 1-based; written before labelled_
  std::vector<uint32_t> component_size_;  // per component id (index 0 unused)
  std::atomic<bool> labelled_{false};
};

}  // namespace cellplan::path
