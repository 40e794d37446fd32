#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include <unistd.h>

#include "test_util.hpp"

namespace obspace {
namespace {

std::filesystem::path writeFile(const std::string& name, const std::string& text) {
  const auto path = std::filesystem::temp_directory_path() /
                    ("obspace_csv_" + std::to_string(::getpid()) + "_" + name);
  std::ofstream(path) << text;
  return path;
}

std::string errorOf(const std::filesystem::path& p) {
  try {
    readPointsCsv(p);
  } catch (const InvalidInput& e) {
    return e.what();
  }
  return "";
}

TEST(Csv, ReadsHeaderBlankLinesAndSigns) {
  const PointMatrix p = readPointsCsv(writeFile("ok.csv", "x,y\n1,2\n\n -3.5 , +4e1\r\n"));
  ASSERT_EQ(p.rows(), 2);
  EXPECT_EQ(p(1, 0), -3.5);
  EXPECT_EQ(p(1, 1), 40.0);
}

TEST(Csv, RoundTrips) {
  const PointMatrix p = test::mixture(50, 4);
  std::ostringstream out;
  writePointsCsv(out, p);
  const PointMatrix q = readPointsCsv(writeFile("rt.csv", out.str()));
  EXPECT_EQ((p - q).cwiseAbs().maxCoeff(), 0.0);
}

TEST(Csv, ErrorsSayWhatAndWhere) {
  EXPECT_NE(errorOf("/nonexistent/obspace.csv").find("no such file"), std::string::npos);
  EXPECT_NE(errorOf(std::filesystem::temp_directory_path()).find("directory"), std::string::npos);
  EXPECT_NE(errorOf(writeFile("empty.csv", "")).find("no samples"), std::string::npos);
  EXPECT_NE(errorOf(writeFile("header.csv", "x,y\n")).find("no samples"), std::string::npos);
  EXPECT_NE(errorOf(writeFile("bad.csv", "x,y\n1,2\n3;4\n")).find(":3: malformed"),
            std::string::npos);
  EXPECT_NE(errorOf(writeFile("three.csv", "1,2,3\n")).find(":1: malformed"), std::string::npos);
  EXPECT_NE(errorOf(writeFile("text.csv", "1,2\nfoo,bar\n")).find(":2: malformed"),
            std::string::npos);
  EXPECT_NE(errorOf(writeFile("nan.csv", "1,2\nnan,4\n")).find(":2: NaN or infinite"),
            std::string::npos);
  EXPECT_NE(errorOf(writeFile("inf.csv", "1,inf\n")).find(":1: NaN or infinite"),
            std::string::npos);
}

}  // namespace
}  // namespace obspace
