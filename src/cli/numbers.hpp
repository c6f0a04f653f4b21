#pragma once
// The number parsing of the command line: option text -> an integer or a real number in a stated
// range, with one wording for every error ("'abc' is not an integer (expected an integer from 8 to
// 100000)"). Plain C++ (no CLI11), so the fuzz target compiles this file alone; command.hpp wraps
// it into CLI11 validators.
#include <cstdint>
#include <limits>
#include <string>

namespace sddt::cli {

// What a numeric option accepts. Integers: decimal digits with an optional sign (an exactly
// integral real such as 1e5 is taken too); reals: decimal notation, finite. Bounds are inclusive,
// except a real's lower bound with min_exclusive ("a positive number": min 0, exclusive).
struct NumberSpec {
  bool integer = false;
  // Integer bounds (the unsigned upper bound reaches 2^64 - 1, for seeds).
  std::int64_t integer_min = INT64_MIN;
  std::uint64_t integer_max = UINT64_MAX;
  // Real bounds (infinite: unbounded on that side).
  double min = -std::numeric_limits<double>::infinity();
  double max = std::numeric_limits<double>::infinity();
  bool min_exclusive = false;

  static NumberSpec Integer(std::int64_t min, std::uint64_t max);
  static NumberSpec Real(double min, double max, bool min_exclusive = false);
  static NumberSpec Positive();     // a real > 0
  static NumberSpec NonNegative();  // a real >= 0
  static NumberSpec Finite();       // any finite real
};

// "an integer from 8 to 100000", "a positive number", "a number from 1e-9 to 1": the words the
// errors and the --help text use.
std::string DescribeNumber(const NumberSpec& spec);

// Parses `text` against `spec`. On success returns "" and sets *canonical to the value in plain
// decimal (integers exactly, reals with 17 significant digits, so converting it back gives the
// same double) and *value (when non-null) to it; otherwise returns the message, e.g. "'abc' is not
// a number (expected a positive number)" or "'0' is out of range (expected an integer >= 1)".
std::string ParseNumber(const std::string& text, const NumberSpec& spec, std::string* canonical,
                        double* value = nullptr);

// A number the way the messages print it: the shortest text that reads back as the same double,
// with a short exponent: 1e-09 prints "1e-9", the largest double "1.7976931348623157e308".
std::string FormatNumber(double value);

}  // namespace sddt::cli
