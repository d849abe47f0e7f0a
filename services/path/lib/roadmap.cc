#include "services/path/lib/roadmap.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <numeric>
#include <queue>
#include <random>
#include <unordered_set>

namespace cellplan::path {
namespace {

constexpr char kMagic[8] = {'C', 'P', 'R', 'O', 'A', 'D', 'M', '1'};
// 2: edges checked with the grouped TCP step bound (DenseSamples).
// 3: empty-handed roadmaps carry the fingers at gripper.release_width (issue #15).
constexpr uint32_t kFormatVersion = 3;

uint64_t Fnv1a(const void* data, size_t n, uint64_t h = 1469598103934665603ull) {
  const auto* p = static_cast<const unsigned char*>(data);
  for (size_t i = 0; i < n; ++i) {
    h ^= p[i];
    h *= 1099511628211ull;
  }
  return h;
}

class Writer {
 public:
  template <class T>
  void Pod(const T& v) { Bytes(&v, sizeof(T)); }
  void Str(const std::string& s) {
    Pod(static_cast<uint32_t>(s.size()));
    Bytes(s.data(), s.size());
  }
  void Bytes(const void* p, size_t n) {
    buf_.append(static_cast<const char*>(p), n);
  }
  std::string& buf() { return buf_; }

 private:
  std::string buf_;
};

class Reader {
 public:
  explicit Reader(const std::string& buf) : buf_(buf) {}
  template <class T>
  bool Pod(T* v) { return Bytes(v, sizeof(T)); }
  bool Str(std::string* s, size_t max_len = 4096) {
    uint32_t n = 0;
    if (!Pod(&n) || n > max_len || pos_ + n > buf_.size()) return false;
    s->assign(buf_.data() + pos_, n);
    pos_ += n;
    return true;
  }
  bool Bytes(void* p, size_t n) {
    if (pos_ + n > buf_.size()) return false;
    std::memcpy(p, buf_.data() + pos_, n);
    pos_ += n;
    return true;
  }
  size_t pos() const { return pos_; }

 private:
  const std::string& buf_;
  size_t pos_ = 0;
};

struct UnionFind {
  explicit UnionFind(size_t n) : parent(n) { std::iota(parent.begin(), parent.end(), 0u); }
  uint32_t Find(uint32_t x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
  }
  void Join(uint32_t a, uint32_t b) { parent[Find(a)] = Find(b); }
  std::vector<uint32_t> parent;
};

}  // namespace

uint64_t RoadmapOptions::Fingerprint() const {
  uint64_t h = Fnv1a(&kFormatVersion, sizeof kFormatVersion);
  const double nums[] = {static_cast<double>(num_nodes), static_cast<double>(k_neighbors),
                         static_cast<double>(seed), gaussian_fraction, gaussian_sigma,
                         seed_fraction, seed_sigma, dense.max_joint_step, dense.max_tcp_step};
  h = Fnv1a(nums, sizeof nums, h);
  for (const Joints& q : seeds) h = Fnv1a(q.data(), sizeof(double) * kDof, h);
  return h;
}

Roadmap::~Roadmap() = default;

std::unique_ptr<Roadmap> Roadmap::Sample(const PlanningSpace& space, const RoadmapOptions& options,
                                         const std::atomic<bool>* stop) {
  auto rm = std::unique_ptr<Roadmap>(new Roadmap());
  rm->options_ = options;
  std::mt19937_64 rng(options.seed);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::normal_distribution<double> normal(0.0, 1.0);
  auto uniform = [&] {
    Joints q;
    for (int j = 0; j < kDof; ++j) q[j] = space.lower[j] + unit(rng) * (space.upper[j] - space.lower[j]);
    return q;
  };
  auto near = [&](const Joints& c, double sigma) {
    Joints q;
    for (int j = 0; j < kDof; ++j) {
      q[j] = std::clamp(c[j] + sigma * normal(rng), space.lower[j], space.upper[j]);
    }
    return q;
  };

  const int n = std::max(2, options.num_nodes);
  const bool have_seeds = !options.seeds.empty();
  const int n_seeded = have_seeds ? static_cast<int>(n * options.seed_fraction) : 0;
  const int n_gauss = static_cast<int>(n * options.gaussian_fraction);
  rm->nodes_.reserve(n);
  for (const Joints& s : options.seeds) {
    if (static_cast<int>(rm->nodes_.size()) >= n_seeded) break;
    if (space.WithinLimits(s) && space.IsValid(s)) rm->nodes_.push_back(s);
  }
  // Bounded attempts so that an (almost) fully blocked space still terminates.
  const long max_attempts = 200L * n;
  long attempts = 0;
  size_t seed_cursor = 0;
  while (static_cast<int>(rm->nodes_.size()) < n && attempts < max_attempts) {
    if (stop && (attempts & 63) == 0 && stop->load()) return nullptr;
    ++attempts;
    const int have = static_cast<int>(rm->nodes_.size());
    if (have < n_seeded) {
      const Joints q = near(options.seeds[seed_cursor++ % options.seeds.size()], options.seed_sigma);
      if (space.IsValid(q)) rm->nodes_.push_back(q);
    } else if (have < n_seeded + n_gauss) {
      // Gaussian sampling: keep the free one of a free/blocked pair close together.
      const Joints a = uniform();
      const Joints b = near(a, options.gaussian_sigma);
      const bool va = space.IsValid(a), vb = space.IsValid(b);
      if (va != vb) rm->nodes_.push_back(va ? a : b);
    } else {
      const Joints q = uniform();
      if (space.IsValid(q)) rm->nodes_.push_back(q);
    }
  }

  // k nearest neighbours, brute force (a few thousand nodes: cheaper than building a tree).
  const size_t m = rm->nodes_.size();
  const int k = std::min<int>(options.k_neighbors, static_cast<int>(m) - 1);
  std::unordered_set<uint64_t> seen;
  std::vector<std::pair<double, uint32_t>> d(m);
  for (uint32_t i = 0; i < m; ++i) {
    if (stop && (i & 31) == 0 && stop->load()) return nullptr;
    for (uint32_t j = 0; j < m; ++j) d[j] = {MotionCost(space, rm->nodes_[i], rm->nodes_[j]), j};
    d[i].first = std::numeric_limits<double>::infinity();
    if (k <= 0) break;
    std::partial_sort(d.begin(), d.begin() + k, d.end());
    for (int t = 0; t < k; ++t) {
      const uint32_t j = d[t].second;
      const uint32_t u = std::min(i, j), v = std::max(i, j);
      if (seen.insert((static_cast<uint64_t>(u) << 32) | v).second) {
        rm->edges_.push_back({u, v, d[t].first});
      }
    }
  }
  rm->state_ = std::make_unique<std::atomic<uint8_t>[]>(rm->edges_.size());
  for (size_t e = 0; e < rm->edges_.size(); ++e) rm->state_[e].store(kUnknown);
  rm->BuildAdjacency();
  return rm;
}

void Roadmap::BuildAdjacency() {
  adjacency_.assign(nodes_.size(), {});
  for (uint32_t e = 0; e < edges_.size(); ++e) {
    adjacency_[edges_[e].u].push_back(e);
    adjacency_[edges_[e].v].push_back(e);
  }
}

bool Roadmap::ValidateAllEdges(const PlanningSpace& space, const std::atomic<bool>* stop) {
  for (size_t e = 0; e < edges_.size(); ++e) {
    if (stop && stop->load()) return false;
    if (state_[e].load(std::memory_order_relaxed) != kUnknown) continue;
    const bool ok = CheckMotion(space, nodes_[edges_[e].u], nodes_[edges_[e].v], options_.dense).valid;
    state_[e].store(ok ? kValid : kInvalid, std::memory_order_relaxed);
  }
  LabelComponents();
  return true;
}

void Roadmap::LabelComponents() {
  if (labelled_.load(std::memory_order_acquire)) return;
  const uint32_t n = static_cast<uint32_t>(nodes_.size());
  UnionFind uf(n);
  for (size_t e = 0; e < edges_.size(); ++e) {
    const uint8_t st = state_[e].load(std::memory_order_relaxed);
    if (st == kUnknown) return;  // not complete
    if (st == kValid) uf.Join(edges_[e].u, edges_[e].v);
  }
  std::vector<uint32_t> root_size(n, 0), first(n, n);
  for (uint32_t i = 0; i < n; ++i) {
    const uint32_t r = uf.Find(i);
    ++root_size[r];
    first[r] = std::min(first[r], i);
  }
  std::vector<uint32_t> roots;
  for (uint32_t r = 0; r < n; ++r)
    if (root_size[r] > 0) roots.push_back(r);
  std::sort(roots.begin(), roots.end(), [&](uint32_t a, uint32_t b) {
    return root_size[a] != root_size[b] ? root_size[a] > root_size[b] : first[a] < first[b];
  });
  std::vector<uint32_t> id_of_root(n, 0);
  component_size_.assign(roots.size() + 1, 0);
  for (size_t k = 0; k < roots.size(); ++k) {
    id_of_root[roots[k]] = static_cast<uint32_t>(k + 1);
    component_size_[k + 1] = root_size[roots[k]];
  }
  component_.resize(n);
  for (uint32_t i = 0; i < n; ++i) component_[i] = id_of_root[uf.Find(i)];
  labelled_.store(true, std::memory_order_release);
}

RoadmapLocation Roadmap::Locate(const PlanningSpace& space, const Joints& q,
                                const DenseCheckOptions& check) const {
  RoadmapLocation out;
  if (!Complete()) return out;
  out.status = LocateStatus::kNotReachable;
  const uint32_t n = static_cast<uint32_t>(nodes_.size());
  const int k = std::min<int>(options_.query_neighbors, static_cast<int>(n));
  std::vector<std::pair<double, uint32_t>> d(n);
  for (uint32_t j = 0; j < n; ++j) d[j] = {MotionCost(space, q, nodes_[j]), j};
  std::partial_sort(d.begin(), d.begin() + k, d.end());
  for (int t = 0; t < k; ++t) {
    const uint32_t j = d[t].second;
    ++out.edges_checked;
    if (!CheckMotion(space, q, nodes_[j], check).valid) continue;
    out.status = LocateStatus::kLocated;
    out.component = component_[j];
    out.component_size = component_size_[out.component];
    return out;
  }
  return out;
}

namespace {
double CruiseTime(const PlanningSpace& space, const Joints& a, const Joints& b) {
  return ((b - a).array().abs() / space.v_max.array()).maxCoeff();
}
}  // namespace

std::vector<std::pair<uint32_t, double>> Roadmap::Links(const PlanningSpace& space, const Joints& q,
                                                        int max_links,
                                                        const DenseCheckOptions& check) const {
  std::vector<std::pair<uint32_t, double>> out;
  if (!Complete()) return out;
  const uint32_t n = static_cast<uint32_t>(nodes_.size());
  const int k = std::min<int>(options_.query_neighbors, static_cast<int>(n));
  std::vector<std::pair<double, uint32_t>> d(n);
  for (uint32_t j = 0; j < n; ++j) d[j] = {MotionCost(space, q, nodes_[j]), j};
  std::partial_sort(d.begin(), d.begin() + k, d.end());
  for (int t = 0; t < k && static_cast<int>(out.size()) < max_links; ++t) {
    const uint32_t j = d[t].second;
    if (CheckMotion(space, q, nodes_[j], check).valid) out.push_back({j, CruiseTime(space, q, nodes_[j])});
  }
  return out;
}

std::vector<double> Roadmap::CruiseTimesFrom(
    const PlanningSpace& space, const std::vector<std::pair<uint32_t, double>>& sources) const {
  std::vector<double> dist(nodes_.size(), std::numeric_limits<double>::infinity());
  using Item = std::pair<double, uint32_t>;
  std::priority_queue<Item, std::vector<Item>, std::greater<Item>> open;
  for (const auto& [v, t] : sources) {
    if (t < dist[v]) {
      dist[v] = t;
      open.push({t, v});
    }
  }
  while (!open.empty()) {
    const auto [d, u] = open.top();
    open.pop();
    if (d > dist[u]) continue;
    for (uint32_t e : adjacency_[u]) {
      if (state_[e].load(std::memory_order_relaxed) != kValid) continue;
      const uint32_t v = edges_[e].u == u ? edges_[e].v : edges_[e].u;
      const double nd = d + CruiseTime(space, nodes_[u], nodes_[v]);
      if (nd < dist[v]) {
        dist[v] = nd;
        open.push({nd, v});
      }
    }
  }
  return dist;
}

RoadmapQueryResult Roadmap::Query(const PlanningSpace& space, const Joints& start, const Joints& goal,
                                  std::chrono::steady_clock::time_point deadline,
                                  const RoadmapOverlay* overlay) const {
  RoadmapQueryResult result;
  // The links from start and goal are checked in the query's whole world; roadmap edges keep their
  // shared static state and, with an overlay, are re-validated against its extra bodies here only.
  const PlanningSpace& ends = overlay ? *overlay->ends : space;
  const uint32_t n = static_cast<uint32_t>(nodes_.size());
  if (n == 0) {
    result.endpoint_unlinked = true;
    return result;
  }
  const uint32_t S = n, G = n + 1;
  auto node = [&](uint32_t i) -> const Joints& { return i == S ? start : i == G ? goal : nodes_[i]; };

  // Temporary edges: start -> its neighbours (ids 0..), neighbours -> goal. Encoded in the search
  // as edge ids >= edges_.size().
  struct TempEdge {
    uint32_t u, v;
    double cost;
    uint8_t state;
  };
  std::vector<TempEdge> temp;
  auto link = [&](const Joints& q, uint32_t self) {
    const int k = std::min<int>(options_.query_neighbors, static_cast<int>(n));
    std::vector<std::pair<double, uint32_t>> d(n);
    for (uint32_t j = 0; j < n; ++j) d[j] = {MotionCost(space, q, nodes_[j]), j};
    std::partial_sort(d.begin(), d.begin() + k, d.end());
    for (int t = 0; t < k; ++t) temp.push_back({self, d[t].second, d[t].first, kUnknown});
  };
  link(start, S);
  link(goal, G);
  std::vector<std::vector<uint32_t>> temp_adj_of(2);  // temp edge ids of S, G
  std::vector<int32_t> goal_link(n, -1), start_link(n, -1);
  for (uint32_t t = 0; t < temp.size(); ++t) {
    (temp[t].u == S ? start_link : goal_link)[temp[t].v] = static_cast<int32_t>(t);
    temp_adj_of[temp[t].u == S ? 0 : 1].push_back(t);
  }
  const uint32_t base = static_cast<uint32_t>(edges_.size());
  std::vector<uint8_t> extra_state(overlay ? edges_.size() : 0, kUnknown);  // this query's only
  auto edge_state = [&](uint32_t e) -> uint8_t {
    if (e >= base) return temp[e - base].state;
    const uint8_t st = state_[e].load(std::memory_order_relaxed);
    if (!overlay || st == kInvalid) return st;
    if (extra_state[e] == kInvalid) return kInvalid;
    return st == kValid && extra_state[e] == kValid ? kValid : kUnknown;
  };

  std::vector<double> g(n + 2);
  std::vector<uint32_t> parent_edge(n + 2), parent(n + 2);
  std::vector<char> closed(n + 2);
  constexpr uint32_t kNone = std::numeric_limits<uint32_t>::max();
  while (true) {
    if (std::chrono::steady_clock::now() >= deadline) {
      result.status = RoadmapQueryStatus::kTimeout;
      return result;
    }
    ++result.searches;
    // A* from S to G over edges not known invalid.
    std::fill(g.begin(), g.end(), std::numeric_limits<double>::infinity());
    std::fill(closed.begin(), closed.end(), 0);
    std::fill(parent.begin(), parent.end(), kNone);
    using Item = std::pair<double, uint32_t>;
    std::priority_queue<Item, std::vector<Item>, std::greater<Item>> open;
    g[S] = 0;
    open.push({MotionCost(space, start, goal), S});
    auto relax = [&](uint32_t from, uint32_t to, uint32_t e, double cost) {
      if (closed[to] || edge_state(e) == kInvalid) return;
      const double ng = g[from] + cost;
      if (ng < g[to]) {
        g[to] = ng;
        parent[to] = from;
        parent_edge[to] = e;
        open.push({ng + (to == G ? 0.0 : MotionCost(space, node(to), goal)), to});
      }
    };
    bool reached = false;
    while (!open.empty()) {
      const auto [f, u] = open.top();
      open.pop();
      if (closed[u]) continue;
      closed[u] = 1;
      if (u == G) {
        reached = true;
        break;
      }
      if (u == S) {
        for (uint32_t t : temp_adj_of[0]) relax(S, temp[t].v, base + t, temp[t].cost);
        continue;
      }
      for (uint32_t e : adjacency_[u]) {
        const uint32_t v = edges_[e].u == u ? edges_[e].v : edges_[e].u;
        relax(u, v, e, edges_[e].cost);
      }
      if (goal_link[u] >= 0) relax(u, G, base + goal_link[u], temp[goal_link[u]].cost);
    }
    if (!reached) {
      result.status = RoadmapQueryStatus::kDisconnected;
      // The search treated unchecked links as free, so the failure holds for the roadmap; it says
      // something about the free space only if both ends really link to it. Check, nearest first.
      for (int side = 0; side < 2; ++side) {
        bool linked = false;
        for (uint32_t t : temp_adj_of[side]) {
          if (temp[t].state == kUnknown) {
            const Joints& q = side == 0 ? start : goal;
            temp[t].state = CheckMotion(ends, q, nodes_[temp[t].v], options_.dense).valid ? kValid
                                                                                          : kInvalid;
            ++result.edges_checked;
          }
          if (temp[t].state == kValid) {
            linked = true;
            break;
          }
        }
        result.endpoint_unlinked |= !linked;
      }
      return result;
    }
    std::vector<uint32_t> path_nodes, path_edges;
    for (uint32_t v = G; v != S; v = parent[v]) {
      path_nodes.push_back(v);
      path_edges.push_back(parent_edge[v]);
    }
    path_nodes.push_back(S);
    std::reverse(path_nodes.begin(), path_nodes.end());
    std::reverse(path_edges.begin(), path_edges.end());
    // Lazy check: the two temporary edges first (most likely to fail), then the rest in order.
    std::vector<size_t> order(path_edges.size());
    std::iota(order.begin(), order.end(), 0);
    if (order.size() >= 2) {
      std::swap(order[1], order.back());
    }
    bool all_valid = true;
    for (size_t idx : order) {
      const uint32_t e = path_edges[idx];
      if (edge_state(e) == kValid) continue;
      const Joints& a = node(path_nodes[idx]);
      const Joints& b = node(path_nodes[idx + 1]);
      bool ok = true;
      if (e >= base) {
        ok = CheckMotion(ends, a, b, options_.dense).valid;
        temp[e - base].state = ok ? kValid : kInvalid;
      } else {
        if (state_[e].load(std::memory_order_relaxed) == kUnknown) {
          ok = CheckMotion(space, a, b, options_.dense).valid;
          state_[e].store(ok ? kValid : kInvalid, std::memory_order_relaxed);
        }
        if (ok && overlay) {
          ok = CheckMotion(*overlay->extra, a, b, options_.dense).valid;
          extra_state[e] = ok ? kValid : kInvalid;
        }
      }
      ++result.edges_checked;
      if (!ok) {
        all_valid = false;
        break;
      }
    }
    if (all_valid) {
      for (uint32_t v : path_nodes) result.path.push_back(node(v));
      result.status = RoadmapQueryStatus::kFound;
      return result;
    }
  }
}

RoadmapStats Roadmap::Stats() const {
  RoadmapStats s;
  s.nodes = static_cast<uint32_t>(nodes_.size());
  UnionFind uf(nodes_.size());
  for (size_t e = 0; e < edges_.size(); ++e) {
    const uint8_t st = state_[e].load(std::memory_order_relaxed);
    if (st == kInvalid) {
      ++s.edges_invalid;
      continue;
    }
    if (st == kUnknown) ++s.edges_unknown;
    ++s.edges;
    uf.Join(edges_[e].u, edges_[e].v);
  }
  std::vector<uint32_t> size(nodes_.size(), 0);
  for (uint32_t i = 0; i < nodes_.size(); ++i) ++size[uf.Find(i)];
  for (uint32_t c : size) {
    if (c > 0) ++s.components;
    s.largest_component = std::max(s.largest_component, c);
  }
  return s;
}

bool Roadmap::Save(const std::string& file, const RoadmapKey& key, std::string* why) const {
  Writer w;
  w.Bytes(kMagic, sizeof kMagic);
  w.Pod(kFormatVersion);
  w.Str(key.cell_hash);
  w.Str(key.context);
  w.Pod(key.options_fingerprint);
  w.Pod(static_cast<uint32_t>(kDof));
  w.Pod(static_cast<uint32_t>(nodes_.size()));
  w.Pod(static_cast<uint32_t>(edges_.size()));
  for (const Joints& q : nodes_) w.Bytes(q.data(), sizeof(double) * kDof);
  for (size_t e = 0; e < edges_.size(); ++e) {
    w.Pod(edges_[e].u);
    w.Pod(edges_[e].v);
    w.Pod(edges_[e].cost);
    w.Pod(state_[e].load(std::memory_order_relaxed));
  }
  const uint64_t sum = Fnv1a(w.buf().data(), w.buf().size());
  w.Pod(sum);
  std::error_code ec;
  const std::filesystem::path target(file);
  if (target.has_parent_path()) std::filesystem::create_directories(target.parent_path(), ec);
  const std::string tmp = file + ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    out.write(w.buf().data(), static_cast<std::streamsize>(w.buf().size()));
    if (!out) {
      if (why) *why = "cannot write " + tmp;
      return false;
    }
  }
  std::filesystem::rename(tmp, target, ec);
  if (ec) {
    if (why) *why = "cannot rename " + tmp + ": " + ec.message();
    return false;
  }
  return true;
}

std::unique_ptr<Roadmap> Roadmap::Load(const std::string& file, const RoadmapKey& key,
                                       const RoadmapOptions& options, std::string* why) {
  auto fail = [&](const std::string& msg) -> std::unique_ptr<Roadmap> {
    if (why) *why = msg;
    return nullptr;
  };
  std::ifstream in(file, std::ios::binary);
  if (!in) return fail("no cache file " + file);
  std::string buf((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (buf.size() < sizeof kMagic + sizeof(uint64_t)) return fail("cache file truncated");
  uint64_t stored_sum = 0;
  std::memcpy(&stored_sum, buf.data() + buf.size() - sizeof stored_sum, sizeof stored_sum);
  if (Fnv1a(buf.data(), buf.size() - sizeof stored_sum) != stored_sum) {
    return fail("cache file checksum mismatch (corrupt)");
  }
  Reader r(buf);
  char magic[sizeof kMagic];
  uint32_t version = 0, dof = 0, n = 0, m = 0;
  std::string hash, context;
  uint64_t fp = 0;
  if (!r.Bytes(magic, sizeof magic) || std::memcmp(magic, kMagic, sizeof kMagic) != 0) {
    return fail("not a roadmap file");
  }
  if (!r.Pod(&version) || version != kFormatVersion) return fail("roadmap format version differs");
  if (!r.Str(&hash) || !r.Str(&context) || !r.Pod(&fp) || !r.Pod(&dof) || !r.Pod(&n) || !r.Pod(&m)) {
    return fail("cache file header truncated");
  }
  if (hash != key.cell_hash) return fail("cell hash differs (stale)");
  if (context != key.context) return fail("context differs");
  if (fp != key.options_fingerprint) return fail("roadmap options differ");
  if (dof != kDof) return fail("joint count differs");
  const size_t expected = r.pos() + size_t{n} * sizeof(double) * kDof +
                          size_t{m} * (2 * sizeof(uint32_t) + sizeof(double) + 1) + sizeof(uint64_t);
  if (expected != buf.size()) return fail("cache file size does not match its header");
  auto rm = std::unique_ptr<Roadmap>(new Roadmap());
  rm->options_ = options;
  rm->nodes_.resize(n);
  for (Joints& q : rm->nodes_) {
    r.Bytes(q.data(), sizeof(double) * kDof);
    if (!q.allFinite()) return fail("non-finite node in cache file");
  }
  rm->edges_.resize(m);
  rm->state_ = std::make_unique<std::atomic<uint8_t>[]>(m);
  for (uint32_t e = 0; e < m; ++e) {
    uint8_t st = 0;
    r.Pod(&rm->edges_[e].u);
    r.Pod(&rm->edges_[e].v);
    r.Pod(&rm->edges_[e].cost);
    r.Pod(&st);
    if (rm->edges_[e].u >= n || rm->edges_[e].v >= n || st > kInvalid ||
        !(rm->edges_[e].cost >= 0)) {
      return fail("bad edge in cache file");
    }
    rm->state_[e].store(st);
  }
  rm->BuildAdjacency();
  rm->LabelComponents();  // complete when it was saved after phase 2
  return rm;
}

}  // namespace cellplan::path
