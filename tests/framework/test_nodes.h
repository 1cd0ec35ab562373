// Node and packet types the framework tests define for themselves, the way a module outside
// framework/ would: a payload type of their own and nodes registered with DDE_NODE.
#pragma once

#include <atomic>
#include <ostream>
#include <vector>

#include "framework/packet.h"

namespace dde::test {

struct Point {
  int x = 0, y = 0;
};
inline std::ostream& operator<<(std::ostream& out, const Point& p) { return out << "(" << p.x << ", " << p.y << ")"; }

// A big payload, to see that it is shared and not copied.
struct Image {
  std::vector<unsigned char> pixels;
};

// A payload without operator<<.
struct Opaque {
  int value = 0;
};

// How many TestCloseProbe nodes have been closed in this process.
std::atomic<int>& closeProbeCount();

// The most process() calls of TestSerialProbe / TestParallelProbe nodes seen running at once
// (reset by the test).
std::atomic<int>& serialProbePeak();
std::atomic<int>& parallelProbePeak();

}  // namespace dde::test

DDE_PACKET_TYPE(dde::test::Point, "TestPoint");
DDE_PACKET_TYPE(dde::test::Opaque, "TestOpaque");
DDE_PACKET_TYPE(dde::test::Image, "TestImage");
