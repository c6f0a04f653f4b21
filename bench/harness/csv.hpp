#pragma once
// The CSV dialect of the harness's files (the results table, the dataset manifest): RFC 4180
// quoting, one record per line.
#include <string>
#include <vector>

namespace sddt::bench {

// The field as written: quoted when it holds a comma, a quote or a newline.
std::string CsvField(const std::string& s);
// Splits one CSV line (RFC 4180 quoting, no embedded newlines; a '\r' outside quotes is dropped).
std::vector<std::string> CsvSplit(const std::string& line);

}  // namespace sddt::bench
