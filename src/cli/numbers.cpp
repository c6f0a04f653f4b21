#include "numbers.hpp"

#include <charconv>
#include <cmath>
#include <system_error>

namespace sddt::cli {
namespace {

// Long option values are quoted in part, control bytes shown as '?': a message stays one line.
constexpr std::size_t kQuoteLimit = 40;

std::string Quote(const std::string& text) {
  std::string quoted = "'";
  for (std::size_t i = 0; i < text.size() && i < kQuoteLimit; ++i) {
    const auto c = static_cast<unsigned char>(text[i]);
    quoted += (c < 0x20 || c == 0x7f) ? '?' : static_cast<char>(c);
  }
  if (text.size() > kQuoteLimit) quoted += "...";
  return quoted + "'";
}

bool IsSpace(char c) {
  return c == ' ' || c == '\t' || c == '\n' || c == '\r' || c == '\f' || c == '\v';
}

bool IsDigit(char c) { return c >= '0' && c <= '9'; }

std::string Trim(const std::string& text) {
  std::size_t begin = 0, end = text.size();
  while (begin < end && IsSpace(text[begin])) ++begin;
  while (end > begin && IsSpace(text[end - 1])) --end;
  return text.substr(begin, end - begin);
}

// The decimal notation both kinds accept: [+-]? (d+ (. d*)? | . d+) ([eE] [+-]? d+)?. Sets
// *digits_only when there is neither a point nor an exponent. *decimal_exponent estimates
// floor(log10(|value|)) (for telling an overflow from an underflow).
bool IsDecimal(const std::string& s, bool* digits_only, long* decimal_exponent) {
  std::size_t i = 0;
  if (i < s.size() && (s[i] == '+' || s[i] == '-')) ++i;
  long integer_digits = 0, leading_fraction_zeros = 0;
  bool nonzero = false, any_digit = false, point = false, exponent = false;
  for (; i < s.size() && IsDigit(s[i]); ++i) {
    any_digit = true;
    if (s[i] != '0' || nonzero) {
      nonzero = true;
      ++integer_digits;
    }
  }
  if (i < s.size() && s[i] == '.') {
    point = true;
    for (++i; i < s.size() && IsDigit(s[i]); ++i) {
      any_digit = true;
      if (!nonzero && s[i] == '0' && integer_digits == 0) ++leading_fraction_zeros;
      if (s[i] != '0') nonzero = true;
    }
  }
  if (!any_digit) return false;
  long exponent_value = 0;
  if (i < s.size() && (s[i] == 'e' || s[i] == 'E')) {
    exponent = true;
    ++i;
    bool negative = false;
    if (i < s.size() && (s[i] == '+' || s[i] == '-')) negative = s[i++] == '-';
    if (i == s.size() || !IsDigit(s[i])) return false;
    for (; i < s.size() && IsDigit(s[i]); ++i) {
      if (exponent_value < 100000000) exponent_value = exponent_value * 10 + (s[i] - '0');
    }
    if (negative) exponent_value = -exponent_value;
  }
  if (i != s.size()) return false;
  *digits_only = !point && !exponent;
  *decimal_exponent = integer_digits > 0 ? integer_digits - 1 + exponent_value
                                         : exponent_value - leading_fraction_zeros - 1;
  return true;
}

bool IsNonFiniteWord(std::string s) {
  for (char& c : s) c = static_cast<char>(c >= 'A' && c <= 'Z' ? c - 'A' + 'a' : c);
  if (!s.empty() && (s[0] == '+' || s[0] == '-')) s.erase(0, 1);
  return s == "inf" || s == "infinity" || s == "nan" || s.rfind("nan(", 0) == 0;
}

std::string Sentence(const std::string& text, const std::string& what, const NumberSpec& spec) {
  return Quote(text) + " " + what + " (expected " + DescribeNumber(spec) + ")";
}

// A signed integer given as sign and magnitude, against the spec's bounds.
bool IntegerInRange(bool negative, std::uint64_t magnitude, const NumberSpec& spec) {
  if (negative && magnitude > 0) {
    if (spec.integer_min >= 0) return false;
    // -(min + 1) + 1 without overflowing at INT64_MIN.
    const std::uint64_t limit = static_cast<std::uint64_t>(-(spec.integer_min + 1)) + 1;
    return magnitude <= limit;
  }
  if (spec.integer_min > 0 && magnitude < static_cast<std::uint64_t>(spec.integer_min)) return false;
  return magnitude <= spec.integer_max;
}

std::string IntegerText(bool negative, std::uint64_t magnitude) {
  return (negative && magnitude > 0 ? "-" : "") + std::to_string(magnitude);
}

std::string ParseInteger(const std::string& text, const std::string& s, const NumberSpec& spec,
                         std::string* canonical, double* value) {
  bool digits_only = false;
  long decimal_exponent = 0;
  if (!IsDecimal(s, &digits_only, &decimal_exponent)) {
    return Sentence(text, IsNonFiniteWord(s) ? "is not a finite integer" : "is not an integer",
                    spec);
  }
  bool negative = s[0] == '-';
  std::uint64_t magnitude = 0;
  if (digits_only) {
    for (std::size_t i = (s[0] == '+' || s[0] == '-') ? 1 : 0; i < s.size(); ++i) {
      const auto digit = static_cast<std::uint64_t>(s[i] - '0');
      if (magnitude > (UINT64_MAX - digit) / 10) return Sentence(text, "is out of range", spec);
      magnitude = magnitude * 10 + digit;
    }
  } else {
    // An exactly integral real such as 1e5 or 100.0.
    if (decimal_exponent > 20) return Sentence(text, "is out of range", spec);
    double real = 0.0;
    const char* begin = s.data() + (s[0] == '+' ? 1 : 0);
    const auto [end, error] = std::from_chars(begin, s.data() + s.size(), real);
    if (end != s.data() + s.size()) return Sentence(text, "is not an integer", spec);
    if (error == std::errc::result_out_of_range) {
      return Sentence(text, decimal_exponent > 0 ? "is out of range" : "is not an integer", spec);
    }
    if (real != std::trunc(real)) return Sentence(text, "is not an integer", spec);
    negative = real < 0.0;
    const double absolute = std::fabs(real);
    if (absolute >= 18446744073709551616.0) return Sentence(text, "is out of range", spec);
    magnitude = static_cast<std::uint64_t>(absolute);
  }
  if (!IntegerInRange(negative, magnitude, spec)) return Sentence(text, "is out of range", spec);
  *canonical = IntegerText(negative, magnitude);
  if (value != nullptr) {
    *value = negative ? -static_cast<double>(magnitude) : static_cast<double>(magnitude);
  }
  return "";
}

std::string ParseReal(const std::string& text, const std::string& s, const NumberSpec& spec,
                      std::string* canonical, double* value) {
  bool digits_only = false;
  long decimal_exponent = 0;
  if (!IsDecimal(s, &digits_only, &decimal_exponent)) {
    return Sentence(text, IsNonFiniteWord(s) ? "is not a finite number" : "is not a number", spec);
  }
  double real = 0.0;
  const char* begin = s.data() + (s[0] == '+' ? 1 : 0);
  const auto [end, error] = std::from_chars(begin, s.data() + s.size(), real);
  if (end != s.data() + s.size()) return Sentence(text, "is not a number", spec);
  if (error == std::errc::result_out_of_range || !std::isfinite(real)) {
    return Sentence(text,
                    decimal_exponent > 0 ? "is out of range" : "is too small to represent", spec);
  }
  const bool below = spec.min_exclusive ? !(real > spec.min) : real < spec.min;
  if (below || real > spec.max) return Sentence(text, "is out of range", spec);
  // 17 significant digits: read back (CLI11 goes through long double) it is the same double.
  char buffer[64];
  const auto written =
      std::to_chars(buffer, buffer + sizeof buffer, real, std::chars_format::general, 17);
  *canonical = std::string(buffer, written.ptr);
  if (value != nullptr) *value = real;
  return "";
}

}  // namespace

NumberSpec NumberSpec::Integer(std::int64_t min, std::uint64_t max) {
  NumberSpec spec;
  spec.integer = true;
  spec.integer_min = min;
  spec.integer_max = max;
  return spec;
}

NumberSpec NumberSpec::Real(double min, double max, bool min_exclusive) {
  NumberSpec spec;
  spec.min = min;
  spec.max = max;
  spec.min_exclusive = min_exclusive;
  return spec;
}

NumberSpec NumberSpec::Positive() {
  return Real(0.0, std::numeric_limits<double>::infinity(), true);
}

NumberSpec NumberSpec::NonNegative() {
  return Real(0.0, std::numeric_limits<double>::infinity());
}

NumberSpec NumberSpec::Finite() {
  return Real(-std::numeric_limits<double>::infinity(), std::numeric_limits<double>::infinity());
}

std::string FormatNumber(double value) {
  if (std::isnan(value)) return "nan";
  if (std::isinf(value)) return value > 0 ? "infinity" : "-infinity";
  char buffer[64];
  const auto written = std::to_chars(buffer, buffer + sizeof buffer, value);
  std::string text(buffer, written.ptr);
  // "1e-09" -> "1e-9", "1e+308" -> "1e308".
  const auto e = text.find('e');
  if (e == std::string::npos) return text;
  std::string mantissa = text.substr(0, e), exponent = text.substr(e + 1);
  std::string sign;
  if (!exponent.empty() && (exponent[0] == '+' || exponent[0] == '-')) {
    if (exponent[0] == '-') sign = "-";
    exponent.erase(0, 1);
  }
  while (exponent.size() > 1 && exponent[0] == '0') exponent.erase(0, 1);
  return mantissa + "e" + sign + exponent;
}

std::string DescribeNumber(const NumberSpec& spec) {
  if (spec.integer) {
    const bool open_below = spec.integer_min == INT64_MIN;
    const bool open_above = spec.integer_max == UINT64_MAX;
    const std::string min = std::to_string(spec.integer_min);
    const std::string max = std::to_string(spec.integer_max);
    if (open_below && open_above) return "an integer";
    if (open_above) {
      if (spec.integer_min == 1) return "a positive integer";
      if (spec.integer_min == 0) return "a non-negative integer";
      return "an integer >= " + min;
    }
    if (open_below) return "an integer <= " + max;
    if (spec.integer_min >= 0 && static_cast<std::uint64_t>(spec.integer_min) == spec.integer_max)
      return "the integer " + min;
    return "an integer from " + min + " to " + max;
  }
  const bool open_below = std::isinf(spec.min) && spec.min < 0;
  const bool open_above = std::isinf(spec.max) && spec.max > 0;
  if (open_below && open_above) return "a finite number";
  if (open_above) {
    if (spec.min == 0.0) return spec.min_exclusive ? "a positive number" : "a non-negative number";
    return (spec.min_exclusive ? "a number > " : "a number >= ") + FormatNumber(spec.min);
  }
  if (open_below) return "a number <= " + FormatNumber(spec.max);
  if (spec.min_exclusive) {
    return "a number above " + FormatNumber(spec.min) + " and at most " + FormatNumber(spec.max);
  }
  return "a number from " + FormatNumber(spec.min) + " to " + FormatNumber(spec.max);
}

std::string ParseNumber(const std::string& text, const NumberSpec& spec, std::string* canonical,
                        double* value) {
  const std::string s = Trim(text);
  if (s.empty()) {
    return "an empty value is not " + std::string(spec.integer ? "an integer" : "a number") +
           " (expected " + DescribeNumber(spec) + ")";
  }
  return spec.integer ? ParseInteger(text, s, spec, canonical, value)
                      : ParseReal(text, s, spec, canonical, value);
}

}  // namespace sddt::cli
