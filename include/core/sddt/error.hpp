#pragma once
// Error types shared by the library and the command line. The CLI maps them onto exit codes:
// InadmissibleSketch -> 3, every other sddt::Error -> 1 (usage errors are CLI11's, exit 2).
#include <charconv>
#include <stdexcept>
#include <string>

namespace sddt {

// Base of every error sddt throws on purpose.
class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Bad or unreadable input; the message names the file, the line or the field and what was
// expected.
class InputError : public Error {
 public:
  using Error::Error;
};

// A sketch that is not a simple closed curve (the CLI exits 3); the message is the report.
class InadmissibleSketch : public InputError {
 public:
  using InputError::InputError;
};

// The shortest text that reads back as the same double ("1e+308", not 309 digits), for messages.
inline std::string ShortestNumber(double value) {
  char text[32];
  const auto result = std::to_chars(text, text + sizeof text, value);
  return std::string(text, result.ptr);
}

}  // namespace sddt
