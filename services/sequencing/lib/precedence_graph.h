#pragma once
// "a before b" relations between items 0..n-1: cycle detection and transitive closure.
#include <cstdint>
#include <utility>
#include <vector>

namespace cellplan::sequencing {

// One directed cycle of the relation as item ids (first item not repeated), or empty if acyclic.
std::vector<int> FindPrecedenceCycle(int num_items, const std::vector<std::pair<int, int>>& before);

// before[a][b] != 0 when a must come before b, directly or transitively. Requires an acyclic relation.
std::vector<std::vector<uint8_t>> PrecedenceClosure(int num_items,
                                                    const std::vector<std::pair<int, int>>& before);

}  // namespace cellplan::sequencing
