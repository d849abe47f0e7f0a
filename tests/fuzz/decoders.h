#pragma once
// The request decoders as the services run them, one entry point each, for the libFuzzer targets
// and for the regression test that replays every saved input. Each must return normally for any
// input: bad input is a StatusError caught here, never a crash, a hang or an unbounded allocation.
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace cellplan::fuzz {

using Decoder = void (*)(const uint8_t* data, size_t size);

struct Target {
  const char* name;  // also the corpus folder, tests/fuzz/corpus/<name>/
  Decoder decode;
};

// rpc_envelope, ik_request, sequence_request, path_request, plan_request, task_file, cell_file.
const std::vector<Target>& Targets();
Decoder FindDecoder(const std::string& name);

}  // namespace cellplan::fuzz
