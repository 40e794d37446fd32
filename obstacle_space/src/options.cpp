#include <obspace/obstacle_space/error.hpp>
#include <obspace/obstacle_space/options.hpp>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <sstream>

namespace obspace {
namespace {

std::string shortest(double v) {
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

std::string quoted(const std::string& key) {
  return "'" + key + "'";
}

}  // namespace

Identity::Identity(std::string method) {
  add("method", std::move(method));
}

Identity& Identity::add(std::string key, std::string value) {
  for (const Entry& e : entries_) {
    if (e.key == key)
      throw InvalidInput("identity: key '" + key + "' given twice");
  }
  entries_.push_back({std::move(key), std::move(value), true});
  return *this;
}

Identity& Identity::add(std::string key, double value) {
  return add(std::move(key), shortest(value));
}
Identity& Identity::add(std::string key, int value) {
  return add(std::move(key), std::to_string(value));
}
Identity& Identity::add(std::string key, std::uint64_t value) {
  return add(std::move(key), std::to_string(value));
}
Identity& Identity::add(std::string key, bool value) {
  return add(std::move(key), std::string(value ? "true" : "false"));
}

Identity& Identity::note(std::string key, std::string value) {
  add(std::move(key), std::move(value));
  entries_.back().compared = false;
  return *this;
}

Identity& Identity::nest(const std::string& prefix, const Identity& inner) {
  for (const Entry& e : inner.entries()) {
    add(prefix + "." + e.key, e.value);
    entries_.back().compared = e.compared;
  }
  return *this;
}

std::string Identity::value(std::string_view key) const {
  for (const Entry& e : entries_) {
    if (e.key == key)
      return e.value;
  }
  return "";
}

std::string Identity::text() const {
  std::string out;
  for (const Entry& e : entries_)
    out += (out.empty() ? "" : " ") + e.key + "=" + e.value;
  return out;
}

std::string Identity::difference(const Identity& other, const std::string& here,
                                 const std::string& there) const {
  auto compared = [](const Identity& id) {
    std::vector<const Entry*> out;
    for (const Entry& e : id.entries())
      if (e.compared)
        out.push_back(&e);
    return out;
  };
  const std::vector<const Entry*> mine = compared(*this), theirs = compared(other);
  auto lookup = [](const std::vector<const Entry*>& list, const std::string& key) {
    const auto it =
        std::find_if(list.begin(), list.end(), [&](const Entry* e) { return e->key == key; });
    return it == list.end() ? nullptr : *it;
  };
  std::string out;
  auto say = [&out](const std::string& what) { out += (out.empty() ? "" : "; ") + what; };
  for (const Entry* e : mine) {
    const Entry* o = lookup(theirs, e->key);
    if (o == nullptr)
      say(e->key + " is " + e->value + " " + here + ", absent " + there);
    else if (o->value != e->value)
      say(e->key + " is " + e->value + " " + here + ", " + o->value + " " + there);
  }
  for (const Entry* o : theirs) {
    if (lookup(mine, o->key) == nullptr)
      say(o->key + " is absent " + here + ", " + o->value + " " + there);
  }
  return out;
}

MethodOptions& MethodOptions::set(const std::string& key, const std::string& value) {
  const auto [it, fresh] = given.emplace(key, value);
  if (!fresh && it->second != value)
    throw InvalidInput("option " + quoted(key) + " given twice (" + it->second + ", " + value +
                       ")");
  return *this;
}

OptionReader::OptionReader(std::string method, const MethodOptions& options)
    : method_(std::move(method)), options_(options) {}

const std::string* OptionReader::find(const std::string& key) {
  read_.insert(key);
  if (const auto it = options_.given.find(key); it != options_.given.end())
    return &it->second;
  if (const auto it = options_.context.find(key); it != options_.context.end())
    return &it->second;
  return nullptr;
}

void OptionReader::fail(const std::string& key, const std::string& what) const {
  throw InvalidInput(method_ + ": option " + quoted(key) + " " + what);
}

bool OptionReader::given(const std::string& key) const {
  return options_.given.count(key) > 0;
}

double OptionReader::number(const std::string& key, double fallback, double lo, double hi) {
  const std::string* v = find(key);
  if (v == nullptr)
    return fallback;
  double x = 0.0;
  const char* end = v->data() + v->size();
  const auto r = std::from_chars(v->data(), end, x);
  if (v->empty() || r.ec != std::errc() || r.ptr != end)
    fail(key, "'" + *v + "' is not a number");
  if (!std::isfinite(x) || x < lo || x > hi) {
    std::ostringstream s;
    s << "is " << *v << ", out of range [" << lo << ", " << hi << "]";
    fail(key, s.str());
  }
  return x;
}

int OptionReader::integer(const std::string& key, int fallback, int lo, int hi) {
  const std::string* v = find(key);
  if (v == nullptr)
    return fallback;
  long long x = 0;
  const char* end = v->data() + v->size();
  const auto r = std::from_chars(v->data(), end, x);
  if (v->empty() || r.ec != std::errc() || r.ptr != end)
    fail(key, "'" + *v + "' is not a whole number");
  if (x < lo || x > hi)
    fail(key,
         "is " + *v + ", out of range [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
  return static_cast<int>(x);
}

std::uint64_t OptionReader::seed(const std::string& key, std::uint64_t fallback) {
  const std::string* v = find(key);
  if (v == nullptr)
    return fallback;
  std::uint64_t x = 0;
  const char* end = v->data() + v->size();
  const auto r = std::from_chars(v->data(), end, x);
  if (v->empty() || r.ec != std::errc() || r.ptr != end)
    fail(key, "'" + *v + "' is not a seed (a whole number in [0, 2^64))");
  return x;
}

std::string OptionReader::text(const std::string& key, const std::string& fallback) {
  const std::string* v = find(key);
  if (v == nullptr)
    return fallback;
  if (v->empty())
    fail(key, "is empty");
  return *v;
}

std::string OptionReader::choice(const std::string& key, const std::string& fallback,
                                 std::initializer_list<const char*> allowed) {
  const std::string v = text(key, fallback);
  std::string list;
  for (const char* a : allowed) {
    if (v == a)
      return v;
    list += (list.empty() ? "" : ", ") + std::string(a);
  }
  fail(key, "is '" + v + "', not one of " + list);
}

bool OptionReader::flag(const std::string& key, bool fallback) {
  const std::string* v = find(key);
  if (v == nullptr)
    return fallback;
  for (const char* yes : {"1", "true", "on", "yes"})
    if (*v == yes)
      return true;
  for (const char* no : {"0", "false", "off", "no"})
    if (*v == no)
      return false;
  fail(key, "is '" + *v + "', not on or off");
}

MethodOptions OptionReader::nested(const std::string& prefix) {
  MethodOptions out;
  const std::string p = prefix + ".";
  for (const auto& [k, v] : options_.given) {
    if (k.starts_with(p)) {
      out.given[k.substr(p.size())] = v;
      read_.insert(k);
    }
  }
  out.context = options_.context;
  return out;
}

void OptionReader::finish() const {
  std::string unread;
  for (const auto& [k, v] : options_.given) {
    if (!read_.count(k))
      unread += (unread.empty() ? "" : ", ") + quoted(k);
  }
  if (unread.empty())
    return;
  std::string known;
  for (const std::string& k : read_) {
    if (k.find('.') == std::string::npos)  // keys it looks for: what it reads (nested aside)
      known += (known.empty() ? "" : ", ") + k;
  }
  throw InvalidInput("method " + method_ + " does not read the option" +
                     (unread.find(',') == std::string::npos ? " " : "s ") + unread +
                     " (its options: " + (known.empty() ? "none" : known) + ")");
}

}  // namespace obspace
