#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace gaitcoach::robot {

// A numeric table as gaitcoach writes it: a header of column names, then one row of numbers
// per line. Numbers are written in the shortest form that reads back to the same double, so a
// table round-trips exactly.
struct CsvTable {
  std::vector<std::string> columns;
  std::vector<std::vector<double>> rows;

  // Index of a column; throws InputError naming the source when it is missing.
  std::size_t column(const std::string& name) const;
  std::optional<std::size_t> find_column(const std::string& name) const;
  std::vector<double> column_values(const std::string& name) const;
  // Throws InputError naming the source for a column not among `known` (a file of another
  // format, or a column added by hand) or a column named twice.
  void expect_only_columns(const std::vector<std::string>& known) const;
  std::string source;  // where it was read from, for error messages
};

// Writes to a temporary file beside `path` and renames it into place: a reader never sees a
// half-written table, and an existing file survives a failed write.
void write_csv(const std::filesystem::path& path, const CsvTable& table);

// Reads a table. Every problem — a missing or empty file, a row with the wrong number of cells,
// a cell that is not a number, NaN or infinity where `allow_non_finite` is false — throws
// InputError naming the file, the line and the column.
CsvTable read_csv(const std::filesystem::path& path, bool allow_non_finite = false);

std::string format_number(double value);
// A text field of a CSV line: as it is, or quoted (inner quotes doubled) when it holds a comma,
// a quote or a line break.
std::string csv_text(const std::string& s);

}  // namespace gaitcoach::robot
