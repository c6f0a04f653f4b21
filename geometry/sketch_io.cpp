// Sketch readers (CSV, JSON) and the CSV writer. Every error names file:line.

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <iterator>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "sddt/atomic_file.hpp"
#include "sddt/error.hpp"
#include "sddt/input_file.hpp"
#include "sddt/sketch.hpp"

namespace sddt {
namespace {

[[noreturn]] void Fail(const std::string& source, int line, const std::string& what) {
  throw InputError(source + ":" + std::to_string(line) + ": " + what);
}

std::string Trim(const std::string& s) {
  const char* ws = " \t\r\n\v\f";
  const auto b = s.find_first_not_of(ws);
  if (b == std::string::npos) return "";
  const auto e = s.find_last_not_of(ws);
  return s.substr(b, e - b + 1);
}

std::string Quote(const std::string& token) {
  std::string shown = token.size() > 40 ? token.substr(0, 40) + "..." : token;
  return "'" + shown + "'";
}

enum class Parsed { kOk, kNotNumber, kNotFinite, kOutOfRange };

Parsed ParseDouble(const std::string& token, double* value) {
  const char* b = token.data();
  const char* e = b + token.size();
  if (b != e && *b == '+') ++b;  // from_chars rejects a leading '+'
  if (b == e) return Parsed::kNotNumber;
  const auto [ptr, ec] = std::from_chars(b, e, *value);
  if (ec == std::errc::result_out_of_range) return Parsed::kOutOfRange;
  if (ec != std::errc() || ptr != e) return Parsed::kNotNumber;
  if (!std::isfinite(*value)) return Parsed::kNotFinite;
  return Parsed::kOk;
}

std::vector<std::string> SplitRow(const std::string& row) {
  std::vector<std::string> tokens;
  if (row.find(',') != std::string::npos) {
    std::string::size_type start = 0;
    while (true) {
      const auto comma = row.find(',', start);
      tokens.push_back(Trim(row.substr(start, comma - start)));
      if (comma == std::string::npos) break;
      start = comma + 1;
    }
  } else {
    std::istringstream ss(row);
    std::string t;
    while (ss >> t) tokens.push_back(t);
  }
  return tokens;
}

// Drops exact consecutive duplicates (not the closing repeat of the first point, which
// CheckAdmissibility handles) and records them in the notes.
// `stroke_starts`: where each stroke after the first begins in `points`; a start that falls on a
// dropped duplicate moves to the next kept point.
Sketch Finish(const std::vector<Eigen::Vector2d>& points, const std::vector<int>& lines,
              const std::string& source, const std::vector<size_t>& stroke_starts = {}) {
  Sketch sketch;
  sketch.source = source;
  std::vector<int> dropped;
  std::vector<Eigen::Vector2d> kept;
  size_t next_start = 0;
  bool pending_start = false;
  for (size_t i = 0; i < points.size(); ++i) {
    if (next_start < stroke_starts.size() && stroke_starts[next_start] == i) {
      pending_start = true;
      ++next_start;
    }
    if (!kept.empty() && points[i] == kept.back()) {
      dropped.push_back(lines[i]);
      continue;
    }
    if (pending_start && !kept.empty())
      sketch.stroke_starts.push_back(static_cast<int>(kept.size()));
    pending_start = false;
    kept.push_back(points[i]);
    sketch.lines.push_back(lines[i]);
  }
  sketch.points.resize(2, static_cast<Eigen::Index>(kept.size()));
  for (size_t i = 0; i < kept.size(); ++i)
    sketch.points.col(static_cast<Eigen::Index>(i)) = kept[i];
  if (!dropped.empty()) {
    std::string list;
    for (size_t i = 0; i < dropped.size() && i < 10; ++i) {
      list += (i ? ", " : "") + std::to_string(dropped[i]);
    }
    if (dropped.size() > 10) list += ", ...";
    sketch.notes.push_back("removed " + std::to_string(dropped.size()) +
                           " exact consecutive duplicate point" + (dropped.size() == 1 ? "" : "s") +
                           " (line" + (dropped.size() == 1 ? " " : "s ") + list + ")");
  }
  return sketch;
}

// ---- JSON with line numbers -------------------------------------------------------------------
// nlohmann's SAX interface reports no positions, so the input iterator records the address of the
// last character the lexer read; the handler turns that into a line number.
class TrackingIterator {
 public:
  using iterator_category = std::input_iterator_tag;
  using value_type = char;
  using difference_type = std::ptrdiff_t;
  using pointer = const char*;
  using reference = const char&;

  TrackingIterator(const char* p, const char** last_read) : p_(p), last_read_(last_read) {}
  reference operator*() const {
    *last_read_ = p_;
    return *p_;
  }
  TrackingIterator& operator++() {
    ++p_;
    return *this;
  }
  TrackingIterator operator++(int) {
    TrackingIterator old = *this;
    ++p_;
    return old;
  }
  bool operator==(const TrackingIterator& o) const { return p_ == o.p_; }
  bool operator!=(const TrackingIterator& o) const { return p_ != o.p_; }

 private:
  const char* p_;
  const char** last_read_;
};

class SketchSax {
 public:
  using json = nlohmann::json;
  SketchSax(const std::string& text, const std::string& source, const char** last_read)
      : text_(text), source_(source), last_read_(last_read) {}

  bool null() { return Scalar("null"); }
  bool boolean(bool) { return Scalar("a boolean"); }
  bool number_integer(json::number_integer_t v) { return Number(static_cast<double>(v)); }
  bool number_unsigned(json::number_unsigned_t v) { return Number(static_cast<double>(v)); }
  bool number_float(json::number_float_t v, const json::string_t&) { return Number(v); }
  bool string(json::string_t&) { return Scalar("a string"); }
  bool binary(json::binary_t&) { return Scalar("binary data"); }

  bool start_object(std::size_t) {
    if (skip_ > 0) return ++skip_, true;
    if (depth_ == 0) {
      depth_ = 1;
      top_is_object_ = true;
      return true;
    }
    if (depth_ == 1 && top_is_object_ && !in_points_value_ && !in_strokes_value_)
      return ++skip_, true;  // another key
    Fail(source_, CurrentLine(), ExpectedHere("an object"));
  }
  bool key(json::string_t& k) {
    if (skip_ > 0) return true;
    in_points_value_ = (k == "points");
    in_strokes_value_ = (k == "strokes");
    if (in_points_value_ || in_strokes_value_) {
      const bool again = in_points_value_ ? saw_points_ : saw_strokes_;
      if (again) Fail(source_, CurrentLine(), "duplicate key \"" + k + "\"");
      if (in_points_value_ ? saw_strokes_ : saw_points_) {
        Fail(source_, CurrentLine(),
             "both \"points\" and \"strokes\": give the sketch as one or the other");
      }
      saw_points_ = saw_points_ || in_points_value_;
      saw_strokes_ = saw_strokes_ || in_strokes_value_;
    }
    return true;
  }
  bool end_object() {
    if (skip_ > 0) return --skip_, true;
    depth_ = 0;
    return true;
  }
  bool start_array(std::size_t) {
    if (skip_ > 0) return ++skip_, true;
    if (depth_ == 0) {  // a bare array of points
      depth_ = 2;
      saw_points_ = true;
      return true;
    }
    if (depth_ == 1) {
      if (in_strokes_value_) {
        depth_ = kInStrokes;
        return true;
      }
      if (!in_points_value_) return ++skip_, true;
      depth_ = 2;
      return true;
    }
    if (depth_ == kInStrokes) {  // one stroke: an array of points
      depth_ = 2;
      stroke_starts_.push_back(points_.size());
      stroke_line_ = CurrentLine();
      return true;
    }
    if (depth_ == 2) {
      depth_ = 3;
      row_.clear();
      row_line_ = CurrentLine();
      return true;
    }
    Fail(source_, CurrentLine(),
         "point " + std::to_string(points_.size()) + ": expected a number, found a nested array");
  }
  bool end_array() {
    if (skip_ > 0) return --skip_, true;
    if (depth_ == 3) {
      if (row_.size() != 2) {
        Fail(source_, row_line_,
             "point " + std::to_string(points_.size()) + ": expected [x, y], found " +
                 std::to_string(row_.size()) + " number" + (row_.size() == 1 ? "" : "s"));
      }
      points_.emplace_back(row_[0], row_[1]);
      lines_.push_back(row_line_);
      depth_ = 2;
      return true;
    }
    if (depth_ == 2 && in_strokes_value_) {
      if (stroke_starts_.back() == points_.size()) {
        Fail(source_, stroke_line_,
             "stroke " + std::to_string(stroke_starts_.size()) +
                 " is empty: expected [[x, y], ...]");
      }
      depth_ = kInStrokes;
      return true;
    }
    if (depth_ == 2) {
      depth_ = top_is_object_ ? 1 : 0;
      in_points_value_ = false;
      return true;
    }
    if (depth_ == kInStrokes) {
      depth_ = 1;
      in_strokes_value_ = false;
      return true;
    }
    return true;
  }
  bool parse_error(std::size_t position, const std::string&, const nlohmann::detail::exception& e) {
    std::string what = e.what();
    // Drop nlohmann's "[json.exception.parse_error.101] parse error at line 1, column 2: " prefix;
    // we give our own line.
    if (!what.empty() && what[0] == '[') {
      const auto close = what.find("] ");
      if (close != std::string::npos) what = what.substr(close + 2);
    }
    if (what.rfind("parse error", 0) == 0) {
      const auto colon = what.find(": ");
      if (colon != std::string::npos) what = what.substr(colon + 2);
    }
    // NaN and Infinity are not JSON; say so when the lexer stopped on one.
    const std::size_t from = position >= 3 ? position - 3 : 0;
    std::string around = text_.substr(std::min(from, text_.size()), 6);
    for (char& c : around) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    const bool nan_or_inf =
        around.find("nan") != std::string::npos || around.find("inf") != std::string::npos;
    Fail(source_, LineAt(position == 0 ? 0 : position - 1),
         "invalid JSON: " + what + (nan_or_inf ? " (NaN and Inf are not allowed)" : ""));
  }

  void Check() const {
    if (!saw_points_ && !saw_strokes_) {
      Fail(source_, 1,
           "expected a JSON object with a \"points\" array [[x, y], ...] or a \"strokes\" array "
           "[[[x, y], ...], ...]");
    }
    if (saw_strokes_ && points_.empty())
      Fail(source_, 1, "\"strokes\" is empty: expected [[[x, y], ...], ...]");
    if (points_.empty()) Fail(source_, 1, "\"points\" is empty: expected [[x, y], ...]");
  }
  const std::vector<Eigen::Vector2d>& points() const { return points_; }
  // Where each stroke after the first begins (indices into points()).
  std::vector<size_t> stroke_starts() const {
    return stroke_starts_.size() > 1
               ? std::vector<size_t>(stroke_starts_.begin() + 1, stroke_starts_.end())
               : std::vector<size_t>{};
  }
  const std::vector<int>& lines() const { return lines_; }

 private:
  int LineAt(std::size_t offset) const {
    offset = std::min(offset, text_.size());
    return 1 + static_cast<int>(std::count(
                   text_.begin(), text_.begin() + static_cast<std::ptrdiff_t>(offset), '\n'));
  }
  // Line of the token just read: for numbers and literals the lexer has read one character past
  // the token, so step back over it unless it still belongs to the token (end of input).
  int CurrentLine() const {
    if (*last_read_ == nullptr) return 1;
    std::size_t offset = static_cast<std::size_t>(*last_read_ - text_.data());
    return LineAt(offset);
  }
  int TokenLine() const {
    if (*last_read_ == nullptr) return 1;
    std::size_t offset = static_cast<std::size_t>(*last_read_ - text_.data());
    const char c = offset < text_.size() ? text_[offset] : ' ';
    const bool part_of_token =
        std::isalnum(static_cast<unsigned char>(c)) || c == '.' || c == '+' || c == '-' || c == '"';
    if (!part_of_token && offset > 0) --offset;
    return LineAt(offset);
  }
  std::string ExpectedHere(const std::string& found) const {
    if (depth_ == 3 || depth_ == 2) {
      return "point " + std::to_string(points_.size()) + ": expected " +
             (depth_ == 2 ? "[x, y]" : "a number") + ", found " + found;
    }
    if (depth_ == kInStrokes)
      return "\"strokes\" must be an array of strokes [[[x, y], ...], ...], found " + found;
    if (depth_ == 1 && in_strokes_value_)
      return "\"strokes\" must be an array of strokes [[[x, y], ...], ...], found " + found;
    if (depth_ == 1) return "\"points\" must be an array [[x, y], ...], found " + found;
    return "expected a JSON object with a \"points\" array, found " + found;
  }
  bool Scalar(const std::string& what) {
    if (skip_ > 0) return true;
    if (depth_ == 1 && !in_points_value_ && !in_strokes_value_) return true;  // another key
    Fail(source_, TokenLine(), ExpectedHere(what));
  }
  bool Number(double v) {
    if (skip_ > 0) return true;
    if (depth_ == 1 && !in_points_value_ && !in_strokes_value_) return true;
    if (depth_ != 3) Fail(source_, TokenLine(), ExpectedHere("a number"));
    if (!std::isfinite(v)) {
      Fail(source_, TokenLine(),
           "point " + std::to_string(points_.size()) + ": coordinate is not finite (out of range)");
    }
    row_.push_back(v);
    return true;
  }

  const std::string& text_;
  const std::string& source_;
  const char** last_read_;
  // 0 top, 1 in the top object, 2 in a points array (or one stroke), 3 in one point, kInStrokes
  // in the strokes array.
  static constexpr int kInStrokes = 4;
  int depth_ = 0;
  int skip_ = 0;  // nesting depth inside a value we ignore
  bool top_is_object_ = false, in_points_value_ = false, saw_points_ = false;
  bool in_strokes_value_ = false, saw_strokes_ = false;
  std::vector<size_t> stroke_starts_;
  int stroke_line_ = 0;
  std::vector<double> row_;
  int row_line_ = 0;
  std::vector<Eigen::Vector2d> points_;
  std::vector<int> lines_;
};

// A stream has no size to check first: read it in chunks up to the sketch file limit.
std::string ReadAll(std::istream& in, const std::string& source) {
  const std::uint64_t limit = MaxInputFileBytes(InputFileKind::kSketch);
  std::string text;
  char buffer[1 << 16];
  while (in) {
    in.read(buffer, sizeof buffer);
    text.append(buffer, static_cast<std::size_t>(in.gcount()));
    if (text.size() > limit) {
      throw InputError(source + ": more than " + std::to_string(limit >> 20) +
                       " MiB read, the limit for a sketch file");
    }
  }
  if (in.bad()) throw InputError(source + ": read error");
  return text;
}

std::string StripBom(std::string text) {
  if (text.size() >= 3 && text.compare(0, 3, "\xEF\xBB\xBF") == 0) text.erase(0, 3);
  return text;
}

Sketch ParseCsv(const std::string& text, const std::string& source) {
  std::istringstream in(text);
  std::vector<Eigen::Vector2d> points;
  std::vector<int> lines;
  std::string raw;
  int line = 0;
  bool header_allowed = true;
  while (std::getline(in, raw)) {
    ++line;
    const auto hash = raw.find('#');
    const std::string row = Trim(hash == std::string::npos ? raw : raw.substr(0, hash));
    if (row.empty()) continue;
    const std::vector<std::string> tokens = SplitRow(row);
    std::vector<double> values(tokens.size());
    std::vector<Parsed> parsed(tokens.size());
    int numeric = 0;
    for (size_t i = 0; i < tokens.size(); ++i) {
      parsed[i] = ParseDouble(tokens[i], &values[i]);
      if (parsed[i] != Parsed::kNotNumber) ++numeric;
    }
    if (header_allowed && numeric == 0) {  // a header line such as "x,y"
      header_allowed = false;
      continue;
    }
    header_allowed = false;
    if (tokens.size() != 2) {
      Fail(source, line,
           "expected 2 columns x,y, found " + std::to_string(tokens.size()) + " in " + Quote(row));
    }
    for (size_t i = 0; i < 2; ++i) {
      const std::string column = i == 0 ? "x" : "y";
      switch (parsed[i]) {
        case Parsed::kOk:
          break;
        case Parsed::kNotNumber:
          Fail(source, line, "column " + column + ": " + Quote(tokens[i]) + " is not a number");
        case Parsed::kNotFinite:
          Fail(source, line,
               "column " + column + ": " + Quote(tokens[i]) +
                   " is not finite (NaN and Inf are not allowed)");
        case Parsed::kOutOfRange:
          Fail(source, line,
               "column " + column + ": " + Quote(tokens[i]) + " is out of the range of a double");
      }
    }
    points.emplace_back(values[0], values[1]);
    lines.push_back(line);
  }
  if (points.empty()) {
    Fail(source, std::max(line, 1),
         line == 0 ? "empty file: expected rows of x,y" : "no points: expected rows of x,y");
  }
  return Finish(points, lines, source);
}

Sketch ParseJson(const std::string& text, const std::string& source) {
  if (Trim(text).empty()) Fail(source, 1, "empty file: expected {\"points\": [[x, y], ...]}");
  const char* last_read = nullptr;
  SketchSax sax(text, source, &last_read);
  TrackingIterator begin(text.data(), &last_read);
  TrackingIterator end(text.data() + text.size(), &last_read);
  nlohmann::json::sax_parse(begin, end, &sax);
  sax.Check();
  return Finish(sax.points(), sax.lines(), source, sax.stroke_starts());
}

bool LooksLikeJson(const std::string& text) {
  const auto b = text.find_first_not_of(" \t\r\n\v\f");
  return b != std::string::npos && (text[b] == '{' || text[b] == '[');
}

}  // namespace

Sketch ReadSketchCsv(std::istream& in, const std::string& source_name) {
  return ParseCsv(StripBom(ReadAll(in, source_name)), source_name);
}

Sketch ReadSketchJson(std::istream& in, const std::string& source_name) {
  return ParseJson(StripBom(ReadAll(in, source_name)), source_name);
}

Sketch ReadSketchText(const std::string& raw, const std::string& source_name) {
  const std::string text = StripBom(raw);
  if (Trim(text).empty())
    Fail(source_name, 1, "empty file: expected rows of x,y or {\"points\": [[x, y], ...]}");
  return LooksLikeJson(text) ? ParseJson(text, source_name) : ParseCsv(text, source_name);
}

Sketch ReadSketch(const std::string& path) {
  return ReadSketchText(ReadInputFile(path, InputFileKind::kSketch), path);
}

void WriteSketchCsv(const Eigen::Matrix2Xd& points, const std::string& path) {
  for (Eigen::Index i = 0; i < points.cols(); ++i) {
    if (!points.col(i).allFinite()) {
      throw InputError(path + ": refusing to write point " + std::to_string(i) + ": not finite");
    }
  }
  std::string text = "x,y\n";
  char row[64];
  for (Eigen::Index i = 0; i < points.cols(); ++i) {
    std::snprintf(row, sizeof row, "%.17g,%.17g\n", points(0, i), points(1, i));
    text += row;
  }
  WriteFileAtomically(path, text);
}

}  // namespace sddt
