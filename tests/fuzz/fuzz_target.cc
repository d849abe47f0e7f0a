// One libFuzzer binary per decoder; CELLPLAN_FUZZ_TARGET names which (set by CMake).
#include "tests/fuzz/decoders.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const cellplan::fuzz::Decoder decode = cellplan::fuzz::FindDecoder(CELLPLAN_FUZZ_TARGET);
  decode(data, size);
  return 0;
}
