#include "nodes/output/vmc.h"

#include <lo/lo.h>

#include <stdexcept>
#include <vector>

namespace dde::output {

VmcHead toVmcHead(const tracking::FaceTrack& face, const Eigen::Vector3d& origin) {
  // P = -I (see vmc.h): positions negate, rotations stay.
  VmcHead head;
  head.position = -(face.translation - origin) / 100.0;
  head.rotation = face.rotation.normalized();
  return head;
}

VmcHead mirrored(const VmcHead& head) {
  VmcHead out = head;
  out.position.x() = -head.position.x();
  out.rotation = Eigen::Quaterniond(head.rotation.w(), head.rotation.x(), -head.rotation.y(), -head.rotation.z());
  return out;
}

namespace {

// arkitNames() with "Left" and "Right" swapped, for the mirror.
std::vector<std::string> swappedNames() {
  std::vector<std::string> out;
  for (std::string_view name : face::arkitNames()) {
    std::string swapped(name);
    if (swapped.ends_with("Left")) swapped.replace(swapped.size() - 4, 4, "Right");
    else if (swapped.ends_with("Right")) swapped.replace(swapped.size() - 5, 5, "Left");
    out.push_back(swapped);
  }
  return out;
}

}  // namespace

std::string_view vmcBlendName(int index, bool mirror) {
  static const std::vector<std::string> swapped = swappedNames();
  return mirror ? std::string_view(swapped.at(index)) : face::arkitNames().at(index);
}

VmcClient::VmcClient(const std::string& host, int port) {
  if (host.empty()) throw std::invalid_argument("the VMC host is empty");
  if (port < 1 || port > 65535)
    throw std::invalid_argument("the VMC port " + std::to_string(port) + " is outside 1..65535");
  address_ = lo_address_new_with_proto(LO_UDP, host.c_str(), std::to_string(port).c_str());
  if (!address_) throw std::invalid_argument("cannot make a UDP address for " + host + ":" + std::to_string(port));
}

VmcClient::~VmcClient() {
  if (address_) lo_address_free(address_);
}

bool VmcClient::send(const std::array<double, face::kArkitCount>& blendshapes, const VmcHead& head, bool mirror) {
  // The bundle owns its messages; liblo copies the paths.
  lo_bundle bundle = lo_bundle_new(LO_TT_IMMEDIATE);
  for (int i = 0; i < face::kArkitCount; ++i) {
    lo_message value = lo_message_new();
    lo_message_add_string(value, std::string(vmcBlendName(i, mirror)).c_str());
    lo_message_add_float(value, static_cast<float>(blendshapes[i]));
    lo_bundle_add_message(bundle, "/VMC/Ext/Blend/Val", value);
  }
  lo_bundle_add_message(bundle, "/VMC/Ext/Blend/Apply", lo_message_new());
  const VmcHead pose = mirror ? mirrored(head) : head;
  lo_message bone = lo_message_new();
  lo_message_add_string(bone, "Head");
  for (double v : {pose.position.x(), pose.position.y(), pose.position.z(), pose.rotation.x(), pose.rotation.y(),
                   pose.rotation.z(), pose.rotation.w()})
    lo_message_add_float(bone, static_cast<float>(v));
  lo_bundle_add_message(bundle, "/VMC/Ext/Bone/Pos", bone);

  const int result = lo_send_bundle(address_, bundle);
  lo_bundle_free_recursive(bundle);
  if (result < 0) {
    ++failed_;
    const char* why = lo_address_errstr(address_);
    lastError_ = why ? why : "unknown error";
    return false;
  }
  ++sent_;
  return true;
}

}  // namespace dde::output
