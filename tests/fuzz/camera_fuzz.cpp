// libFuzzer target: camera reader (see tests/fuzz/README.md).
#include "fuzz_bodies.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  sddt::fuzz::FuzzCamera(data, size);
  return 0;
}
