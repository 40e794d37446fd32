#pragma once
/// \file
/// A method's options as a user gives them (text by key), the reader each factory parses them
/// with, and the identity every generator states: what makes its output.

#include <cstdint>
#include <initializer_list>
#include <map>
#include <set>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace obspace {

/// What makes a generator's spaces: its method and every setting that changes them, as ordered
/// (key, value) text pairs, "method" first (numbers in shortest round-trip form). Two generators
/// with equal identities give the same space for the same samples and alpha. Entries added with
/// note() describe (a model's file name) and are not compared. Certificates and every output
/// record identities; a certificate is applied only to a generator of equal identity.
class Identity {
 public:
  Identity() = default;
  explicit Identity(std::string method);

  /// Appends a compared entry; the key must be new.
  Identity& add(std::string key, std::string value);
  Identity& add(std::string key, const char* value) {
    return add(std::move(key), std::string(value));
  }
  Identity& add(std::string key, double value);
  Identity& add(std::string key, int value);
  Identity& add(std::string key, std::uint64_t value);
  Identity& add(std::string key, bool value);
  /// Appends a descriptive entry that comparisons ignore.
  Identity& note(std::string key, std::string value);
  /// Appends every entry of inner with keys "prefix.key" (multi's base method).
  Identity& nest(const std::string& prefix, const Identity& inner);

  struct Entry {
    std::string key, value;
    bool compared = true;
  };
  const std::vector<Entry>& entries() const { return entries_; }
  /// The value of key, or "" when absent.
  std::string value(std::string_view key) const;
  std::string method() const { return value("method"); }
  bool empty() const { return entries_.empty(); }

  /// "method=ilp grid=128 ..." (compared and descriptive entries).
  std::string text() const;
  /// "" when the compared entries are equal, else every difference in this identity's order,
  /// e.g. "model_fnv1a64 is 1b2c... here, 9f01... there; family is sensor here, motion there" (a
  /// key missing on one side says "absent"); `here` and `there` name the two sides.
  std::string difference(const Identity& other, const std::string& here = "here",
                         const std::string& there = "there") const;
  bool operator==(const Identity& other) const { return difference(other).empty(); }

 private:
  std::vector<Entry> entries_;
};

/// One method's options as given: text by key (from command-line flags, a scene, a config), and
/// defaults the context offers (an evaluation's family, for nn) that only a method reading them
/// takes. Keys "base.K" are for a nested method (multi's base).
struct MethodOptions {
  std::map<std::string, std::string> given;
  std::map<std::string, std::string> context;
  /// given[key] = value; throws InvalidInput if key is already given another value.
  MethodOptions& set(const std::string& key, const std::string& value);
  bool empty() const { return given.empty() && context.empty(); }
};

/// One option a method reads: key, default (as text) and what it does (help and docs).
struct OptionSpec {
  std::string key, fallback, description;
};

/// Reads a method's options once, each checked against its range; finish() refuses every given
/// option the method did not read, naming the method. Factories use one reader per generator.
class OptionReader {
 public:
  OptionReader(std::string method, const MethodOptions& options);

  double number(const std::string& key, double fallback, double lo, double hi);
  int integer(const std::string& key, int fallback, int lo, int hi);
  std::uint64_t seed(const std::string& key, std::uint64_t fallback);
  std::string text(const std::string& key, const std::string& fallback);
  std::string choice(const std::string& key, const std::string& fallback,
                     std::initializer_list<const char*> allowed);
  /// "1"/"0", "true"/"false", "on"/"off", "yes"/"no".
  bool flag(const std::string& key, bool fallback);
  /// True if the option was given (not only offered by the context).
  bool given(const std::string& key) const;
  /// The options under "prefix." (prefix stripped, context passed on), all taken as read here:
  /// the nested method's own reader refuses what it does not know.
  MethodOptions nested(const std::string& prefix);
  /// Throws InvalidInput naming the method and the given options it does not read.
  void finish() const;

 private:
  const std::string* find(const std::string& key);
  [[noreturn]] void fail(const std::string& key, const std::string& what) const;
  std::string method_;
  const MethodOptions& options_;
  std::set<std::string> read_;
};

}  // namespace obspace
