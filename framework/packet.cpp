#include "framework/packet.h"

namespace dde {

namespace {
std::atomic<std::int64_t> livePayloads{0};
}

detail::PayloadBase::PayloadBase() { livePayloads.fetch_add(1, std::memory_order_relaxed); }
detail::PayloadBase::~PayloadBase() { livePayloads.fetch_sub(1, std::memory_order_relaxed); }

std::int64_t Packet::liveCount() { return livePayloads.load(std::memory_order_relaxed); }

}  // namespace dde
