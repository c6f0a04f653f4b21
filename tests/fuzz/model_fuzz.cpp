// libFuzzer target: model reader and what a loaded model computes (see tests/fuzz/README.md).
#include "model_fuzz_body.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  sddt::fuzz::FuzzModel(data, size);
  return 0;
}
