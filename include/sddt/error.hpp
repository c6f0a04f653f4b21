#pragma once
// Error types shared by the library and the command line. The CLI maps them onto exit codes:
// InputError and SolverError -> 1, InadmissibleSketch -> 3 (usage errors are CLI11's, exit 2).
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

}  // namespace sddt
