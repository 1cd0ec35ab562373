#include "framework/stats.h"

#include <bit>
#include <cmath>
#include <cstdio>

namespace dde {

// Values below 32 have a bucket each; above, bucket = 32 * (exponent - 4) + the 5 bits
// after the leading one.
int LatencyHistogram::bucketOf(std::uint64_t value) {
  if (value < 32) return static_cast<int>(value);
  const int exponent = 63 - std::countl_zero(value);  // >= 5
  return 32 * (exponent - 4) + static_cast<int>((value >> (exponent - 5)) & 31);
}

double LatencyHistogram::bucketMiddle(int bucket) {
  if (bucket < 32) return bucket;
  const int exponent = bucket / 32 + 4, mantissa = bucket % 32;
  const double lower = std::ldexp(32 + mantissa, exponent - 5);
  return lower + std::ldexp(0.5, exponent - 5);
}

void LatencyHistogram::record(std::uint64_t nanoseconds) {
  buckets_[bucketOf(nanoseconds)].fetch_add(1, std::memory_order_relaxed);
}

std::uint64_t LatencyHistogram::count() const {
  std::uint64_t total = 0;
  for (const auto& bucket : buckets_) total += bucket.load(std::memory_order_relaxed);
  return total;
}

double LatencyHistogram::quantile(double q) const {
  const std::uint64_t total = count();
  if (total == 0) return 0;
  const auto rank = static_cast<std::uint64_t>(std::ceil(q * static_cast<double>(total)));
  std::uint64_t seen = 0;
  for (int i = 0; i < kBuckets; ++i) {
    seen += buckets_[i].load(std::memory_order_relaxed);
    if (seen >= rank && seen > 0) return bucketMiddle(i);
  }
  return bucketMiddle(kBuckets - 1);
}

std::string formatStats(const std::vector<NodeStats>& stats) {
  std::size_t nameWidth = 4, typeWidth = 4;
  for (const auto& s : stats) {
    nameWidth = std::max(nameWidth, s.name.size());
    typeWidth = std::max(typeWidth, s.type.size());
  }
  std::string out;
  char line[512];
  std::snprintf(line, sizeof line, "%-*s  %-*s  %9s  %9s  %7s  %9s  %9s\n", static_cast<int>(nameWidth), "node",
                static_cast<int>(typeWidth), "type", "in", "out", "drops", "p50 ms", "p99 ms");
  out += line;
  for (const auto& s : stats) {
    std::snprintf(line, sizeof line, "%-*s  %-*s  %9lld  %9lld  %7lld  %9.3f  %9.3f\n", static_cast<int>(nameWidth),
                  s.name.c_str(), static_cast<int>(typeWidth), s.type.c_str(), static_cast<long long>(s.packetsIn),
                  static_cast<long long>(s.packetsOut), static_cast<long long>(s.drops), s.p50Ms, s.p99Ms);
    out += line;
  }
  return out;
}

}  // namespace dde
