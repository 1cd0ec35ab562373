// Packets: the immutable, timestamped values that travel along graph edges.
//
// A Packet holds a shared pointer to a const payload, so fanning a 640x480 frame out to
// three nodes copies a pointer, never the pixels. A default-constructed Packet is empty: the
// runtime sends empty packets for outputs a node did not emit, so every node sees every
// timestamp of the stream (see node.h).
//
// Payload types are open: any copyable or movable C++ type can travel once it has a readable
// name for messages and validation, declared ONCE at global scope in the header that defines
// the type (so every translation unit agrees):
//
//   struct FaceTrack { ... };
//   DDE_PACKET_TYPE(FaceTrack, "FaceTrack");
//
//   Packet p = Packet::make(FaceTrack{...}, timestamp);
//   const FaceTrack& track = p.get<FaceTrack>();   // throws PacketTypeError on a mismatch
//
// Port types are compared by identity of the PacketType object (one per C++ type). The
// special type `dde::AnyPacket` on a port accepts (input) or produces (output) any type.
#pragma once

#include <atomic>
#include <cstdint>
#include <memory>
#include <ostream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>

namespace dde {

// Microseconds on the stream's clock (for a video: the frame's presentation time).
using Timestamp = std::int64_t;

// Specialised by DDE_PACKET_TYPE; an unspecialised use is a compile error naming the type.
template <class T>
struct PacketTypeName;

// Run-time description of one payload type.
struct PacketType {
  std::string_view name;
  // Text for `Print`-style sinks: uses operator<< when the type has one, else "<Name>".
  std::string (*describe)(const void* payload);
};

// Marker type: a port of type AnyPacket matches every packet type.
struct AnyPacket {};

template <class T>
const PacketType& packetType();

// Thrown when a packet is read as the wrong type or read while empty.
class PacketTypeError : public std::logic_error {
  using std::logic_error::logic_error;
};

namespace detail {
// Base of every payload holder: counts live payloads so tests can prove nothing leaks.
struct PayloadBase {
  PayloadBase();
  virtual ~PayloadBase();
  PayloadBase(const PayloadBase&) = delete;
  PayloadBase& operator=(const PayloadBase&) = delete;
};

template <class T>
struct Payload final : PayloadBase {
  template <class... Args>
  explicit Payload(Args&&... args) : value(std::forward<Args>(args)...) {}
  const T value;
};

template <class T>
std::string describePayload(const void* payload) {
  if constexpr (requires(std::ostream& out, const T& value) { out << value; }) {
    std::ostringstream out;
    out << *static_cast<const T*>(payload);
    return out.str();
  } else {
    return "<" + std::string(PacketTypeName<T>::value) + ">";
  }
}
}  // namespace detail

template <class T>
const PacketType& packetType() {
  static const PacketType type{PacketTypeName<T>::value, &detail::describePayload<T>};
  return type;
}

class Packet {
 public:
  Packet() = default;  // empty

  template <class T>
  static Packet make(T value, Timestamp timestamp) {
    using Value = std::decay_t<T>;
    auto holder = std::make_shared<const detail::Payload<Value>>(std::move(value));
    const void* raw = &holder->value;
    return Packet(std::shared_ptr<const void>(std::move(holder), raw), &packetType<Value>(),
                  timestamp);
  }

  bool empty() const { return payload_ == nullptr; }
  Timestamp timestamp() const { return timestamp_; }
  // The payload's type; nullptr for an empty packet.
  const PacketType* type() const { return type_; }
  std::string typeName() const { return type_ ? std::string(type_->name) : "empty"; }

  template <class T>
  bool holds() const {
    return type_ == &packetType<T>();
  }

  template <class T>
  const T& get() const {
    if (empty()) throw PacketTypeError("read of an empty packet as " + std::string(packetType<T>().name));
    if (!holds<T>())
      throw PacketTypeError("packet holds " + typeName() + ", read as " +
                            std::string(packetType<T>().name));
    return *static_cast<const T*>(payload_.get());
  }

  // The same payload (shared, not copied) at another timestamp.
  Packet at(Timestamp timestamp) const { return Packet(payload_, type_, timestamp); }

  // Human-readable payload ("empty" for an empty packet).
  std::string describe() const { return empty() ? "empty" : type_->describe(payload_.get()); }

  // Payloads alive in the whole process (for leak tests).
  static std::int64_t liveCount();

 private:
  Packet(std::shared_ptr<const void> payload, const PacketType* type, Timestamp timestamp)
      : payload_(std::move(payload)), type_(type), timestamp_(timestamp) {}

  std::shared_ptr<const void> payload_;
  const PacketType* type_ = nullptr;
  Timestamp timestamp_ = 0;
};

}  // namespace dde

// Declares the readable NAME of payload type TYPE. Use at global scope, in the header that
// defines TYPE. Names are UpperCamel, like node types: DDE_PACKET_TYPE(cv::Mat, "Image").
#define DDE_PACKET_TYPE(TYPE, NAME)                 \
  template <>                                       \
  struct dde::PacketTypeName<TYPE> {                \
    static constexpr const char* value = NAME;      \
  }

DDE_PACKET_TYPE(dde::AnyPacket, "Any");
DDE_PACKET_TYPE(bool, "Bool");
DDE_PACKET_TYPE(std::int64_t, "Int");
DDE_PACKET_TYPE(double, "Double");
DDE_PACKET_TYPE(std::string, "String");
