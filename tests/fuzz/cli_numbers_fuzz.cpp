// libFuzzer target: the command line's number parsing (src/cli/numbers.cpp; see README.md).
#include "cli_numbers_body.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  sddt::fuzz::FuzzCliNumbers(data, size);
  return 0;
}
