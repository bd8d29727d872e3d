// A strict CSV reader for numeric tables with a header row: every data row
// has one finite number per header column. Errors name the row and column
// ("<source>:3: column 'v2' (4): 'abc' is not a number"). Blank lines are
// skipped; '\r\n' line ends are accepted.
#pragma once

#include <istream>
#include <string>
#include <vector>

namespace soadyn {

struct CsvTable {
  std::vector<std::string> header;
  std::vector<std::vector<double>> rows;
  std::vector<int> line;  // source line of each row, for error messages

  // Index of column `name`, or −1.
  int column(const std::string& name) const;
};

CsvTable read_csv(std::istream& in, const std::string& source);
CsvTable parse_csv(const std::string& text, const std::string& source);

}  // namespace soadyn
