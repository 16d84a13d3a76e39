#include "robot/io/csv_table.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <fstream>
#include <sstream>

#include "robot/error.hpp"
#include "robot/io/atomic_write.hpp"
#include "robot/io/text_file.hpp"

namespace gaitcoach::robot {

std::optional<std::size_t> CsvTable::find_column(const std::string& name) const {
  for (std::size_t i = 0; i < columns.size(); ++i) {
    if (columns[i] == name) return i;
  }
  return std::nullopt;
}

std::size_t CsvTable::column(const std::string& name) const {
  const auto i = find_column(name);
  if (!i) {
    throw InputError((source.empty() ? std::string("table") : source) + ": missing column '" +
                     name + "'");
  }
  return *i;
}

std::vector<double> CsvTable::column_values(const std::string& name) const {
  const std::size_t c = column(name);
  std::vector<double> out;
  out.reserve(rows.size());
  for (const auto& row : rows) out.push_back(row[c]);
  return out;
}

void CsvTable::expect_only_columns(const std::vector<std::string>& known) const {
  const std::string where = source.empty() ? std::string("table") : source;
  for (std::size_t i = 0; i < columns.size(); ++i) {
    if (std::find(known.begin(), known.end(), columns[i]) == known.end()) {
      throw InputError(where + ": unexpected column '" + columns[i] + "' (column " +
                       std::to_string(i + 1) + "; not one of this file's " +
                       std::to_string(known.size()) + ")");
    }
    if (std::find(columns.begin(), columns.begin() + static_cast<std::ptrdiff_t>(i), columns[i]) !=
        columns.begin() + static_cast<std::ptrdiff_t>(i)) {
      throw InputError(where + ": column '" + columns[i] + "' appears twice");
    }
  }
}

std::string format_number(double value) {
  if (std::isnan(value)) return "nan";
  if (std::isinf(value)) return value > 0 ? "inf" : "-inf";
  char buffer[64];
  const auto result = std::to_chars(buffer, buffer + sizeof buffer, value);
  return std::string(buffer, result.ptr);
}

void write_csv(const std::filesystem::path& path, const CsvTable& table) {
  for (const auto& row : table.rows) {
    if (row.size() != table.columns.size()) {
      throw std::logic_error("write_csv: a row does not match the header of " + path.string());
    }
  }
  if (path.has_parent_path()) std::filesystem::create_directories(path.parent_path());
  std::string text;
  for (std::size_t i = 0; i < table.columns.size(); ++i) {
    text += (i ? "," : "") + table.columns[i];
  }
  text += '\n';
  for (const auto& row : table.rows) {
    for (std::size_t i = 0; i < row.size(); ++i) {
      if (i) text += ',';
      text += format_number(row[i]);
    }
    text += '\n';
  }
  write_file_atomic(path, text);
}

CsvTable read_csv(const std::filesystem::path& path, bool allow_non_finite) {
  std::istringstream in(read_text_file(path));
  CsvTable table;
  table.source = path.string();
  std::string line;
  if (!std::getline(in, line) || line.empty()) {
    throw InputError(path.string() + ": empty file, expected a header line");
  }
  if (!line.empty() && line.back() == '\r') line.pop_back();
  {
    std::stringstream header(line);
    std::string name;
    while (std::getline(header, name, ',')) table.columns.push_back(name);
  }
  std::size_t line_number = 1;
  while (std::getline(in, line)) {
    ++line_number;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty()) continue;
    std::vector<double> row;
    row.reserve(table.columns.size());
    std::size_t start = 0;
    while (true) {
      const std::size_t comma = line.find(',', start);
      const std::string_view cell(line.data() + start,
                                  (comma == std::string::npos ? line.size() : comma) - start);
      const std::size_t col = row.size();
      const std::string where =
          path.string() + ":" + std::to_string(line_number) + ": column " +
          (col < table.columns.size() ? "'" + table.columns[col] + "'" : std::to_string(col + 1));
      double value = 0.0;
      if (cell == "nan" || cell == "inf" || cell == "-inf") {
        if (!allow_non_finite)
          throw InputError(where + ": '" + std::string(cell) + "' is not a finite number");
        value = cell == "nan" ? NAN : (cell == "inf" ? INFINITY : -INFINITY);
      } else {
        const auto r = std::from_chars(cell.data(), cell.data() + cell.size(), value);
        if (cell.empty() || r.ec != std::errc() || r.ptr != cell.data() + cell.size()) {
          throw InputError(where + ": '" + std::string(cell) + "' is not a number");
        }
      }
      row.push_back(value);
      if (comma == std::string::npos) break;
      start = comma + 1;
    }
    if (row.size() != table.columns.size()) {
      throw InputError(path.string() + ":" + std::to_string(line_number) + ": " +
                       std::to_string(row.size()) + " cells, expected " +
                       std::to_string(table.columns.size()) + " (truncated file?)");
    }
    table.rows.push_back(std::move(row));
  }
  return table;
}

std::string csv_text(const std::string& s) {
  if (s.find_first_of(",\"\n\r") == std::string::npos) return s;
  std::string quoted = "\"";
  for (char c : s) {
    if (c == '"') quoted += '"';
    quoted += c;
  }
  return quoted + "\"";
}

}  // namespace gaitcoach::robot
