#pragma once
// The body of the fuzz_cli_numbers target, shared with its corpus replay test
// (cli_reliability_test.cpp). The first byte picks one of the number specs the subcommands use,
// the rest is the option text. Contract checked: ParseNumber either accepts, and then the
// canonical text it hands CLI11 converts (with CLI11's own conversion) to the same value, within
// the bounds; or refuses with one short printable line that says what was expected.
#include <CLI/CLI.hpp>

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <limits>
#include <string>

#include "numbers.hpp"

namespace sddt::fuzz {

inline void CheckNumber(bool condition) {
  if (!condition) std::abort();
}

inline const cli::NumberSpec& CliNumberSpec(std::uint8_t which) {
  using cli::NumberSpec;
  static const NumberSpec kSpecs[] = {
      NumberSpec::Integer(8, 100000),                           // fit --samples
      NumberSpec::Integer(1, 256),                              // --blocks
      NumberSpec::Integer(0, 255),                              // extract --threshold
      NumberSpec::Integer(1, std::numeric_limits<int>::max()),  // init --width
      NumberSpec::Integer(0, UINT64_MAX),                       // --seed
      NumberSpec::Integer(INT64_MIN, UINT64_MAX),               // any integer
      NumberSpec::Integer(-5, 5),
      NumberSpec::Real(0.0, 1.0),                               // --max-gap
      NumberSpec::Real(1e-9, 1.0),                              // --tolerance
      NumberSpec::Real(1e-9, 180.0),                            // --corner-angle
      NumberSpec::Positive(),                                   // --duration, --dt
      NumberSpec::NonNegative(),                                // --regularization
      NumberSpec::Finite(),                                     // --centre, --start
      NumberSpec::Real(-1e300, 1e300, true),
  };
  return kSpecs[which % (sizeof kSpecs / sizeof kSpecs[0])];
}

inline void FuzzCliNumbers(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return;
  const cli::NumberSpec& spec = CliNumberSpec(data[0]);
  const std::string text(reinterpret_cast<const char*>(data) + 1, size - 1);
  std::string canonical;
  double value = std::numeric_limits<double>::quiet_NaN();
  const std::string error = cli::ParseNumber(text, spec, &canonical, &value);
  if (!error.empty()) {
    // One short, printable line that says what was expected.
    CheckNumber(error.size() < 300);
    for (const char c : error) CheckNumber(static_cast<unsigned char>(c) >= 0x20 && c != 0x7f);
    CheckNumber(error.find("(expected ") != std::string::npos);
    return;
  }
  CheckNumber(!canonical.empty() && std::isfinite(value));
  if (spec.integer) {
    // CLI11 converts the canonical text exactly, and it lies within the bounds.
    if (!canonical.empty() && canonical[0] == '-') {
      std::int64_t v = 0;
      CheckNumber(CLI::detail::lexical_cast(canonical, v));
      CheckNumber(v >= spec.integer_min && v < 0);
      CheckNumber(static_cast<double>(v) == value);
    } else {
      std::uint64_t v = 0;
      CheckNumber(CLI::detail::lexical_cast(canonical, v));
      CheckNumber(v <= spec.integer_max);
      CheckNumber(spec.integer_min <= 0 || v >= static_cast<std::uint64_t>(spec.integer_min));
      CheckNumber(static_cast<double>(v) == value);
    }
  } else {
    double v = 0.0;
    CheckNumber(CLI::detail::lexical_cast(canonical, v));
    CheckNumber(v == value);
    CheckNumber(spec.min_exclusive ? v > spec.min : v >= spec.min);
    CheckNumber(v <= spec.max);
    // The messages' short form reads back as the same number.
    const std::string shown = cli::FormatNumber(v);
    CheckNumber(std::strtod(shown.c_str(), nullptr) == v);
  }
  CheckNumber(!cli::DescribeNumber(spec).empty());
}

}  // namespace sddt::fuzz
