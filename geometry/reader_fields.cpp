// Checked reading of the camera and scene files' fields (see camera_io_internal.hpp): the nesting
// bound, JSON with nlohmann's error prefix dropped, numbers, positive integers, matrices and
// poses. Every error names the file and the field.
#include <algorithm>
#include <cmath>
#include <cstring>
#include <sstream>
#include <vector>

#include <Eigen/SVD>

#include "camera_io_internal.hpp"
#include "sddt/error.hpp"

namespace sddt::geometry_internal {

using nlohmann::json;

namespace {

[[noreturn]] void TooDeep(const std::string& name, int line) {
  throw InputError(name + ": line " + std::to_string(line) + ": nested deeper than " +
                   std::to_string(kMaxNesting) + " levels (the limit for a camera or scene file)");
}

// JSON, and YAML's flow collections: brackets outside quoted strings.
void CheckFlowNesting(const std::string& text, const std::string& name, bool yaml) {
  int depth = 0, line = 1;
  char quote = 0;
  bool line_start = true;  // YAML: only spaces so far on this line (a '#' starts a comment)
  for (std::size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (c == '\n') {
      ++line;
      line_start = true;
      continue;
    }
    if (quote != 0) {
      if (c == '\\' && quote == '"') {
        ++i;  // an escaped character (never a newline that would need counting in valid input)
      } else if (c == quote) {
        quote = 0;
      }
      continue;
    }
    const bool after_space = i > 0 && (text[i - 1] == ' ' || text[i - 1] == '\t');
    if (yaml && c == '#' && (line_start || after_space)) {
      while (i + 1 < text.size() && text[i + 1] != '\n') ++i;  // a comment
      continue;
    }
    if (c != ' ' && c != '\t' && c != '\r') line_start = false;
    if (c == '"' || (yaml && c == '\'')) {
      // YAML: an apostrophe inside a plain scalar (O'Brien) opens no string.
      if (c == '"' || i == 0 || std::string(" \t[{,:\n").find(text[i - 1]) != std::string::npos)
        quote = c;
    } else if (c == '[' || c == '{') {
      if (++depth > kMaxNesting) TooDeep(name, line);
    } else if ((c == ']' || c == '}') && depth > 0) {
      --depth;
    }
  }
}

// YAML block structure: indentation levels (a stack of indentations) plus the "- " and "? "
// indicators that open a nested collection on the same line ("- - - x").
void CheckBlockNesting(const std::string& text, const std::string& name) {
  std::vector<std::size_t> indents;
  std::istringstream in(text);
  std::string raw;
  int line = 0;
  while (std::getline(in, raw)) {
    ++line;
    const std::size_t indent = raw.find_first_not_of(' ');
    if (indent == std::string::npos || raw[indent] == '#' || raw[indent] == '\r') continue;
    while (!indents.empty() && indents.back() > indent) indents.pop_back();
    if (indents.empty() || indents.back() < indent) indents.push_back(indent);
    std::size_t depth = indents.size();
    for (std::size_t i = indent; i + 1 < raw.size() && (raw[i] == '-' || raw[i] == '?') &&
                                 (raw[i + 1] == ' ' || raw[i + 1] == '\t');) {
      ++depth;
      i = raw.find_first_not_of(" \t", i + 1);
      if (i == std::string::npos) break;
    }
    if (depth > static_cast<std::size_t>(kMaxNesting)) TooDeep(name, line);
  }
}

// Open elements; comments, CDATA, processing instructions and declarations open none.
void CheckXmlNesting(const std::string& text, const std::string& name) {
  int depth = 0;
  auto line_at = [&](std::size_t offset) {
    const auto end = text.begin() + static_cast<std::ptrdiff_t>(offset);
    return 1 + static_cast<int>(std::count(text.begin(), end, '\n'));
  };
  std::size_t i = 0;
  while ((i = text.find('<', i)) != std::string::npos) {
    auto skip_past = [&](const char* end) {
      const std::size_t e = text.find(end, i);
      i = e == std::string::npos ? text.size() : e + std::strlen(end);
    };
    if (text.compare(i, 4, "<!--") == 0) {
      skip_past("-->");
    } else if (text.compare(i, 9, "<![CDATA[") == 0) {
      skip_past("]]>");
    } else if (text.compare(i, 2, "<?") == 0) {
      skip_past("?>");
    } else if (text.compare(i, 2, "<!") == 0) {
      skip_past(">");
    } else if (text.compare(i, 2, "</") == 0) {
      if (depth > 0) --depth;
      skip_past(">");
    } else {
      // A start tag: find its '>' outside attribute quotes; "/>" closes it at once.
      const std::size_t start = i;
      char quote = 0;
      for (++i; i < text.size(); ++i) {
        if (quote != 0) {
          if (text[i] == quote) quote = 0;
        } else if (text[i] == '"' || text[i] == '\'') {
          quote = text[i];
        } else if (text[i] == '>') {
          break;
        }
      }
      const bool empty_element = i < text.size() && text[i - 1] == '/';
      if (!empty_element && ++depth > kMaxNesting) TooDeep(name, line_at(start));
      ++i;
    }
  }
}

}  // namespace

void CheckNesting(const std::string& text, const std::string& name, TextSyntax syntax) {
  switch (syntax) {
    case TextSyntax::kJson:
      CheckFlowNesting(text, name, false);
      break;
    case TextSyntax::kYaml:
      CheckBlockNesting(text, name);
      CheckFlowNesting(text, name, true);
      break;
    case TextSyntax::kXml:
      CheckXmlNesting(text, name);
      break;
  }
}

json ParseJson(const std::string& text, const std::string& name) {
  CheckNesting(text, name, TextSyntax::kJson);
  try {
    return json::parse(text);
  } catch (const json::exception& e) {
    // parse_error (syntax, with line and column) or out_of_range (a number like 1e999).
    std::string message = e.what();
    // Drop nlohmann's "[json.exception.parse_error.101] " prefix.
    const auto bracket = message.find("] ");
    if (message.rfind("[json.exception", 0) == 0 && bracket != std::string::npos) {
      message = message.substr(bracket + 2);
    }
    throw InputError(name + ": invalid JSON: " + message);
  }
}

double Number(const json& j, const std::string& name, const std::string& where) {
  if (!j.is_number()) throw InputError(name + ": " + where + ": expected a number");
  const double value = j.get<double>();
  if (!std::isfinite(value)) throw InputError(name + ": " + where + ": expected a finite number");
  return value;
}

int PositiveInteger(const json& j, const std::string& name, const std::string& where) {
  if (!j.is_number()) throw InputError(name + ": " + where + ": expected a positive integer");
  const double value = j.get<double>();
  if (!(value >= 1 && value <= 1e9) || value != std::floor(value)) {
    throw InputError(name + ": " + where + ": expected a positive integer");
  }
  return static_cast<int>(value);
}

Eigen::MatrixXd NumberMatrix(const json& j, int rows, int cols, const std::string& name,
                             const std::string& where) {
  const std::string expected = name + ": " + where + ": expected a " + std::to_string(rows) + "x" +
                               std::to_string(cols) + " array of numbers";
  if (!j.is_array() || static_cast<int>(j.size()) != rows) throw InputError(expected);
  Eigen::MatrixXd m(rows, cols);
  for (int r = 0; r < rows; ++r) {
    const json& row = j[r];
    if (!row.is_array() || static_cast<int>(row.size()) != cols) throw InputError(expected);
    for (int c = 0; c < cols; ++c) {
      if (!row[c].is_number()) throw InputError(expected);
      m(r, c) =
          Number(row[c], name, where + "[" + std::to_string(r) + "][" + std::to_string(c) + "]");
    }
  }
  return m;
}

Eigen::VectorXd NumberVector(const json& j, const std::string& name, const std::string& where) {
  if (!j.is_array()) throw InputError(name + ": " + where + ": expected an array of numbers");
  Eigen::VectorXd v(static_cast<Eigen::Index>(j.size()));
  for (std::size_t i = 0; i < j.size(); ++i) {
    v(static_cast<Eigen::Index>(i)) = Number(j[i], name, where + "[" + std::to_string(i) + "]");
  }
  return v;
}

Eigen::Vector3d Vector3(const json& j, const std::string& name, const std::string& where) {
  if (!j.is_array() || j.size() != 3) {
    throw InputError(name + ": " + where + ": expected an array of 3 numbers");
  }
  return NumberVector(j, name, where);
}

namespace {

Eigen::Isometry3d Pose(const Eigen::Matrix4d& T, const std::string& name,
                       const std::string& where) {
  const Eigen::RowVector4d last = T.row(3);
  if ((last - Eigen::RowVector4d(0, 0, 0, 1)).cwiseAbs().maxCoeff() > 1e-9) {
    throw InputError(name + ": " + where + ": the last row must be [0, 0, 0, 1]");
  }
  const Eigen::Matrix3d R = T.topLeftCorner<3, 3>();
  const double orthogonality = (R.transpose() * R - Eigen::Matrix3d::Identity()).norm();
  if (orthogonality > 1e-6) {
    std::ostringstream out;
    out << name << ": " << where
        << ": the rotation part is not orthonormal (|R^T R - I| = " << orthogonality << ")";
    throw InputError(out.str());
  }
  if (R.determinant() < 0) {
    throw InputError(name + ": " + where + ": the rotation part is a reflection (det < 0)");
  }
  // Snap to the nearest rotation so that rounding in the file does not leak into the maths.
  Eigen::JacobiSVD<Eigen::Matrix3d> svd(R, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() = svd.matrixU() * svd.matrixV().transpose();
  X.translation() = T.topRightCorner<3, 1>();
  return X;
}

}  // namespace

Eigen::Isometry3d PoseFromJson(const json& j, const std::string& name, const std::string& where) {
  return Pose(NumberMatrix(j, 4, 4, name, where), name, where);
}

}  // namespace sddt::geometry_internal
