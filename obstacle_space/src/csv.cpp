#include <obspace/obstacle_space/csv.hpp>
#include <obspace/obstacle_space/error.hpp>

#include <charconv>
#include <cmath>
#include <fstream>
#include <iomanip>
#include <istream>
#include <limits>
#include <optional>
#include <string>
#include <system_error>
#include <vector>

namespace obspace {
namespace {

std::string_view trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t'))
    s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\r'))
    s.remove_suffix(1);
  return s;
}

// Parses a whole field as a double; nullopt if it is not entirely a number. NaN and infinities
// parse (so they can be reported as such rather than as "malformed").
std::optional<double> parseNumber(std::string_view field) {
  field = trim(field);
  if (field.empty())
    return std::nullopt;
  if (field.front() == '+')
    field.remove_prefix(1);
  double value = 0.0;
  const auto [end, ec] = std::from_chars(field.data(), field.data() + field.size(), value);
  if (ec != std::errc() || end != field.data() + field.size())
    return std::nullopt;
  return value;
}

}  // namespace

PointMatrix readPointsCsv(const std::filesystem::path& path) {
  const std::string where = path.string();
  std::error_code ec;
  if (!std::filesystem::exists(path, ec))
    throw MissingFile(where + ": no such file");
  if (std::filesystem::is_directory(path, ec))
    throw InvalidInput(where + ": is a directory");
  std::ifstream in(path);
  if (!in)
    throw InvalidInput(where + ": cannot be opened for reading");
  return readPointsCsv(in, where);
}

PointMatrix readPointsCsv(std::istream& in, const std::string& where) {
  std::vector<double> xs, ys;
  std::string line;
  std::size_t line_no = 0;
  bool seen_content = false;
  while (std::getline(in, line)) {
    ++line_no;
    const std::string_view row = trim(line);
    if (row.empty())
      continue;
    const std::string at = where + ":" + std::to_string(line_no) + ": ";
    const std::size_t comma = row.find(',');
    const bool first = !seen_content;
    seen_content = true;
    std::optional<double> x, y;
    if (comma != std::string_view::npos && row.find(',', comma + 1) == std::string_view::npos) {
      x = parseNumber(row.substr(0, comma));
      y = parseNumber(row.substr(comma + 1));
    }
    if (!x || !y) {
      // A header: the first row, with no numeric field at all (e.g. "x,y").
      if (first && !parseNumber(row.substr(0, comma)) &&
          (comma == std::string_view::npos || !parseNumber(row.substr(comma + 1)))) {
        continue;
      }
      throw InvalidInput(at + "malformed row '" + std::string(row) + "' (expected x,y)");
    }
    if (!std::isfinite(*x) || !std::isfinite(*y)) {
      throw InvalidInput(at + "NaN or infinite value in '" + std::string(row) + "'");
    }
    xs.push_back(*x);
    ys.push_back(*y);
  }
  if (in.bad())
    throw InvalidInput(where + ": read error");
  if (xs.empty())
    throw InvalidInput(where + ": no samples in file");
  PointMatrix points(static_cast<Eigen::Index>(xs.size()), 2);
  for (std::size_t i = 0; i < xs.size(); ++i) {
    points(static_cast<Eigen::Index>(i), 0) = xs[i];
    points(static_cast<Eigen::Index>(i), 1) = ys[i];
  }
  return points;
}

void writePointsCsv(std::ostream& out, const PointMatrix& points) {
  out << "x,y\n" << std::setprecision(std::numeric_limits<double>::max_digits10);
  for (Eigen::Index i = 0; i < points.rows(); ++i) {
    out << points(i, 0) << ',' << points(i, 1) << '\n';
  }
}

}  // namespace obspace
