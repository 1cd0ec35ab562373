// Per-node run statistics: packets in and out, drops, and the time process() takes
// (p50/p99), printed by `dde run --stats`.
#pragma once

#include <array>
#include <atomic>
#include <cstdint>
#include <string>
#include <vector>

namespace dde {

// A lock-free histogram of durations in nanoseconds with 32 buckets per power of two, so a
// quantile is known to within 1/64 of its value either way (plenty for p50/p99 of process
// times) at a fixed 16 KiB per node, whatever the run's length.
class LatencyHistogram {
 public:
  void record(std::uint64_t nanoseconds);
  std::uint64_t count() const;
  // The Q-quantile (0 < q <= 1) in nanoseconds, the middle of its bucket; 0 when empty.
  double quantile(double q) const;

 private:
  static constexpr int kBuckets = 2048;
  static int bucketOf(std::uint64_t value);
  static double bucketMiddle(int bucket);
  std::array<std::atomic<std::uint64_t>, kBuckets> buckets_{};
};

struct NodeStats {
  std::string name, type;
  std::int64_t packetsIn = 0;   // non-empty packets received (back edges included)
  std::int64_t packetsOut = 0;  // non-empty packets emitted
  std::int64_t drops = 0;       // inputs an async node dropped because it was busy
  std::int64_t calls = 0;       // process() calls
  double p50Ms = 0, p99Ms = 0;  // process() time
};

// A fixed-width table of STATS for the terminal.
std::string formatStats(const std::vector<NodeStats>& stats);

}  // namespace dde
