#include <obspace/obstacle_space/cluster.hpp>
#include <obspace/obstacle_space/error.hpp>

#include <bit>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <stdexcept>

namespace obspace {
namespace {

static_assert(std::endian::native == std::endian::little, "records are little-endian");

}  // namespace

const Cluster& orLocal(const std::shared_ptr<const Cluster>& cluster) {
  static const LocalCluster local;
  return cluster ? *cluster : local;
}

std::vector<std::string> gatherWork(const Cluster& cluster,
                                    const std::function<std::string()>& work, bool everyone) {
  std::string mine;
  std::exception_ptr error;
  std::uint64_t kind = 0;  // 0: fine, 1: InvalidInput, 2: any other error
  std::string message;
  try {
    mine = work();
  } catch (const InvalidInput& e) {
    error = std::current_exception();
    kind = 1;
    message = e.what();
  } catch (const std::exception& e) {
    error = std::current_exception();
    kind = 2;
    message = e.what();
  } catch (...) {
    error = std::current_exception();
    kind = 2;
    message = "unknown error";
  }
  // Everyone learns whether anyone failed before results are exchanged.
  RecordWriter status;
  status.u64(kind).str(message);
  const std::vector<std::string> all = cluster.allgather(status.take());
  for (std::size_t r = 0; r < all.size(); ++r) {
    RecordReader s(all[r]);
    const std::uint64_t k = s.u64();
    if (k == 0)
      continue;
    if (error)
      std::rethrow_exception(error);
    const std::string what =
        "rank " + std::to_string(r) + " of " + std::to_string(all.size()) + " failed: " + s.str();
    if (k == 1)
      throw InvalidInput(what);
    throw std::runtime_error(what);
  }
  return everyone ? cluster.allgather(mine) : cluster.gather(mine);
}

RecordWriter& RecordWriter::f64(double v) {
  char b[8];
  std::memcpy(b, &v, 8);
  bytes_.append(b, 8);
  return *this;
}

RecordWriter& RecordWriter::u64(std::uint64_t v) {
  char b[8];
  std::memcpy(b, &v, 8);
  bytes_.append(b, 8);
  return *this;
}

RecordWriter& RecordWriter::str(const std::string& s) {
  u64(s.size());
  bytes_ += s;
  return *this;
}

RecordWriter& RecordWriter::f64s(std::span<const double> v) {
  u64(v.size());
  if (!v.empty())
    bytes_.append(reinterpret_cast<const char*>(v.data()), 8 * v.size());
  return *this;
}

double RecordReader::f64() {
  need(8);
  double v;
  std::memcpy(&v, bytes_.data() + at_, 8);
  at_ += 8;
  return v;
}

std::uint64_t RecordReader::u64() {
  need(8);
  std::uint64_t v;
  std::memcpy(&v, bytes_.data() + at_, 8);
  at_ += 8;
  return v;
}

std::string RecordReader::str() {
  const std::uint64_t n = u64();
  need(n);
  std::string s = bytes_.substr(at_, n);
  at_ += n;
  return s;
}

std::vector<double> RecordReader::f64s() {
  const std::uint64_t n = u64();
  if (n > remaining() / 8)
    throw std::runtime_error("record: shorter than its length says");
  std::vector<double> v(n);
  if (n > 0)
    std::memcpy(v.data(), bytes_.data() + at_, 8 * n);
  at_ += 8 * n;
  return v;
}

void RecordReader::need(std::uint64_t n) const {
  if (n > remaining())
    throw std::runtime_error("record: shorter than its length says");
}

}  // namespace obspace
