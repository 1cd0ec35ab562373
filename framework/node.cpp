#include "framework/node.h"

#include <cstdlib>
#include <iostream>

#include "framework/text.h"

namespace dde {

namespace {
[[noreturn]] void contractBug(const std::string& message) {
  std::cerr << "dde: node registration error: " << message << "\n";
  std::abort();
}
}  // namespace

NodeContract& NodeContract::summary(std::string text) {
  summary_ = std::move(text);
  return *this;
}

NodeContract& NodeContract::addInput(PortSpec port) {
  if (!text::isUpperSnake(port.tag)) contractBug("input tag '" + port.tag + "' is not UPPER_SNAKE");
  if (inputIndex(port.tag) >= 0) contractBug("input tag '" + port.tag + "' declared twice");
  inputs_.push_back(std::move(port));
  return *this;
}

NodeContract& NodeContract::addOutput(PortSpec port) {
  if (!text::isUpperSnake(port.tag)) contractBug("output tag '" + port.tag + "' is not UPPER_SNAKE");
  if (outputIndex(port.tag) >= 0) contractBug("output tag '" + port.tag + "' declared twice");
  outputs_.push_back(std::move(port));
  return *this;
}

NodeContract& NodeContract::addParam(ParamSpec param) {
  if (!text::isSnakeCase(param.name)) contractBug("parameter '" + param.name + "' is not snake_case");
  if (findParam(param.name)) contractBug("parameter '" + param.name + "' declared twice");
  params_.push_back(std::move(param));
  return *this;
}

namespace {
// A declared default must be one of the values it allows.
void checkDefault(const ParamSpec& param) {
  if (param.defaultValue && param.violation(*param.defaultValue))
    contractBug("parameter '" + param.name + "': its default " + formatParamValue(*param.defaultValue) + " is not " +
                param.allowedText());
}
}  // namespace

NodeContract& NodeContract::range(std::optional<double> min, std::optional<double> max) {
  if (params_.empty()) contractBug("range() before any parameter");
  ParamSpec& param = params_.back();
  if (param.type != ParamType::Int && param.type != ParamType::Double)
    contractBug("parameter '" + param.name + "' is not a number; range() is for numbers");
  param.min = min;
  param.max = max;
  checkDefault(param);
  return *this;
}

NodeContract& NodeContract::choices(std::vector<std::string> values) {
  if (params_.empty()) contractBug("choices() before any parameter");
  ParamSpec& param = params_.back();
  if (param.type != ParamType::String) contractBug("parameter '" + param.name + "' is not a string; choices() is for strings");
  param.choices = std::move(values);
  checkDefault(param);
  return *this;
}

NodeContract& NodeContract::serial() {
  concurrency_ = Concurrency::Serial;
  return *this;
}

NodeContract& NodeContract::everyFrame() {
  everyFrame_ = true;
  return *this;
}

NodeContract& NodeContract::parallel() {
  concurrency_ = Concurrency::Parallel;
  return *this;
}

int NodeContract::inputIndex(std::string_view tag) const {
  for (std::size_t i = 0; i < inputs_.size(); ++i)
    if (inputs_[i].tag == tag) return static_cast<int>(i);
  return -1;
}

int NodeContract::outputIndex(std::string_view tag) const {
  for (std::size_t i = 0; i < outputs_.size(); ++i)
    if (outputs_[i].tag == tag) return static_cast<int>(i);
  return -1;
}

const ParamSpec* NodeContract::findParam(std::string_view name) const {
  for (const auto& param : params_)
    if (param.name == name) return &param;
  return nullptr;
}

ProcessContext::ProcessContext(const NodeContract& contract, std::string_view nodeName,
                               Timestamp timestamp, std::span<const Packet> inputs,
                               std::span<Packet> outputs)
    : contract_(contract), nodeName_(nodeName), timestamp_(timestamp), inputs_(inputs), outputs_(outputs) {}

const Packet& ProcessContext::input(std::string_view tag) const {
  const int index = contract_.inputIndex(tag);
  if (index < 0)
    throw std::logic_error("node '" + std::string(nodeName_) + "' reads input '" + std::string(tag) +
                           "' that its contract does not declare");
  return inputs_[index];
}

void ProcessContext::emit(std::string_view tag, const Packet& packet) {
  const int index = contract_.outputIndex(tag);
  if (index < 0)
    throw std::logic_error("node '" + std::string(nodeName_) + "' emits on output '" + std::string(tag) +
                           "' that its contract does not declare");
  const PortSpec& port = contract_.outputs()[index];
  if (packet.empty()) return;
  if (port.type != &packetType<AnyPacket>() && port.type != packet.type())
    throw std::logic_error("node '" + std::string(nodeName_) + "' emits " + packet.typeName() + " on " +
                           port.tag + ", declared as " + std::string(port.type->name));
  if (!outputs_[index].empty())
    throw std::logic_error("node '" + std::string(nodeName_) + "' emits twice on " + port.tag +
                           " at timestamp " + std::to_string(timestamp_));
  outputs_[index] = packet.at(timestamp_);
}

void ProcessContext::setTimestamp(Timestamp timestamp) {
  if (!contract_.isSource())
    throw std::logic_error("node '" + std::string(nodeName_) + "' sets a timestamp but is not a source");
  timestamp_ = timestamp;
  timestampSet_ = true;
}

NodeRegistry& NodeRegistry::instance() {
  static NodeRegistry registry;
  return registry;
}

void NodeRegistry::add(Entry entry) {
  if (!text::isUpperCamel(entry.name)) contractBug("node type name '" + entry.name + "' is not UpperCamel");
  if (entries_.count(entry.name)) contractBug("node type '" + entry.name + "' registered twice");
  const std::string name = entry.name;
  entries_.emplace(name, std::move(entry));
}

const NodeRegistry::Entry* NodeRegistry::find(std::string_view name) const {
  auto it = entries_.find(name);
  return it == entries_.end() ? nullptr : &it->second;
}

std::vector<std::string> NodeRegistry::names() const {
  std::vector<std::string> list;
  for (const auto& [name, entry] : entries_) list.push_back(name);
  return list;
}

}  // namespace dde
