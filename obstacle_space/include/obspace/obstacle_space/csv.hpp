#pragma once
/// \file
/// Reading and writing sample files: CSV with x,y rows and an optional header row.

#include <filesystem>
#include <istream>
#include <ostream>
#include <string>

#include <obspace/obstacle_space/samples.hpp>

namespace obspace {

/// Reads x,y rows [m]. The first non-blank line may be a header (any non-numeric text); blank
/// lines are skipped. Throws InvalidInput naming the file and line for a missing or unreadable
/// file, an empty file, a malformed row, or a NaN or infinite value. The count and spread are
/// checked by Samples, not here.
PointMatrix readPointsCsv(const std::filesystem::path& path);
/// The same from a stream; `where` names it in messages.
PointMatrix readPointsCsv(std::istream& in, const std::string& where);

/// Writes an "x,y" header and one row per point, with round-trip precision.
void writePointsCsv(std::ostream& out, const PointMatrix& points);

}  // namespace obspace
