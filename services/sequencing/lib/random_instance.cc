#include "services/sequencing/lib/random_instance.h"

#include <cmath>
#include <random>
#include <string>

namespace cellplan::sequencing {

RandomInstanceSpec Ur5LikeSpec(int workpieces, int configs, uint64_t seed) {
  RandomInstanceSpec s;
  s.workpieces = workpieces;
  s.grasp_configs = s.putaway_configs = configs;
  s.lower.assign(6, -2 * M_PI);
  s.upper.assign(6, 2 * M_PI);
  s.lower[2] = -M_PI;
  s.upper[2] = M_PI;
  s.v_max.assign(6, M_PI);
  s.a_max.assign(6, M_PI);
  s.seed = seed;
  return s;
}

SequencingProblem MakeRandomInstance(const RandomInstanceSpec& spec) {
  std::mt19937_64 rng(spec.seed);
  // Portable uniform reals (std distributions differ between standard libraries).
  auto uniform = [&rng]() { return static_cast<double>(rng() >> 11) * 0x1.0p-53; };
  auto config = [&]() {
    Config q(spec.lower.size());
    for (size_t j = 0; j < q.size(); ++j) q[j] = spec.lower[j] + (spec.upper[j] - spec.lower[j]) * uniform();
    return q;
  };
  SequencingProblem p;
  p.start = config();
  p.end = config();
  p.v_max = spec.v_max;
  p.a_max = spec.a_max;
  p.grasp_dwell_s = p.putaway_dwell_s = spec.dwell_s;
  for (int i = 0; i < spec.workpieces; ++i) {
    SeqWorkpiece w;
    w.id = "w" + std::to_string(i);
    for (int k = 0; k < spec.grasp_configs; ++k) w.grasp.push_back(config());
    for (int k = 0; k < spec.putaway_configs; ++k) w.putaway.push_back(config());
    p.workpieces.push_back(std::move(w));
  }
  if (spec.precedence_probability > 0) {
    for (int i = 0; i < spec.workpieces; ++i)
      for (int j = i + 1; j < spec.workpieces; ++j)
        if (uniform() < spec.precedence_probability) p.precedence.emplace_back("w" + std::to_string(j), "w" + std::to_string(i));
  }
  if (spec.forbidden_probability > 0) {
    using K = SeqNodeRef::Kind;
    auto maybe = [&](SeqNodeRef a, SeqNodeRef b) {
      if (uniform() < spec.forbidden_probability) p.forbidden.push_back({a, b});
    };
    for (int j = 0; j < spec.workpieces; ++j) {
      const std::string id = "w" + std::to_string(j);
      for (int g = 0; g < spec.grasp_configs; ++g) {
        maybe({K::kStart, "", 0}, {K::kGrasp, id, g});
        for (int q = 0; q < spec.putaway_configs; ++q) maybe({K::kGrasp, id, g}, {K::kPutaway, id, q});
      }
      for (int q = 0; q < spec.putaway_configs; ++q) {
        maybe({K::kPutaway, id, q}, {K::kEnd, "", 0});
        for (int i = 0; i < spec.workpieces; ++i) {
          if (i == j) continue;
          for (int g = 0; g < spec.grasp_configs; ++g)
            maybe({K::kPutaway, id, q}, {K::kGrasp, "w" + std::to_string(i), g});
        }
      }
    }
  }
  return p;
}

}  // namespace cellplan::sequencing
