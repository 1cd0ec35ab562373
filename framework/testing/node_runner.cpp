#include "framework/testing/node_runner.h"

#include <stdexcept>

#include "framework/text.h"

namespace dde::testing {

NodeRunner::NodeRunner(const std::string& type, const std::map<std::string, std::string>& params, std::string nodeName) {
  entry_ = NodeRegistry::instance().find(type);
  if (!entry_)
    throw std::invalid_argument("unknown node type '" + type + "'" + text::didYouMean(type, NodeRegistry::instance().names()));
  const NodeContract& contract = entry_->contract;
  std::map<std::string, ParamValue> values;
  for (const auto& [name, textValue] : params) {
    const ParamSpec* spec = contract.findParam(name);
    if (!spec) throw std::invalid_argument("node type " + type + " has no parameter '" + name + "'");
    std::string expected;
    auto value = parseParamValue(textValue, spec->type, &expected);
    if (!value)
      throw std::invalid_argument("parameter '" + name + "' of " + type + " expects " + expected + ", got '" + textValue + "'");
    if (const auto violation = spec->violation(*value))
      throw std::invalid_argument("parameter '" + name + "' of " + type + " " + *violation);
    values[name] = *value;
  }
  for (const auto& spec : contract.params()) {
    if (values.count(spec.name)) continue;
    if (!spec.defaultValue) throw std::invalid_argument(type + " needs parameter '" + spec.name + "'");
    values[spec.name] = *spec.defaultValue;
  }
  params_ = NodeParams(std::move(nodeName), type, std::move(values));
  outputs_.resize(contract.outputs().size());
}

NodeRunner& NodeRunner::push(const std::string& tag, Packet packet) {
  const int port = entry_->contract.inputIndex(tag);
  if (port < 0) throw std::invalid_argument(entry_->name + " has no input '" + tag + "'");
  auto& slots = inputs_[packet.timestamp()];
  slots.resize(entry_->contract.inputs().size());
  if (!slots[port].empty())
    throw std::invalid_argument("two packets pushed on " + tag + " at timestamp " + std::to_string(packet.timestamp()));
  slots[port] = std::move(packet);
  return *this;
}

void NodeRunner::run(int maxSourceCalls) {
  const NodeContract& contract = entry_->contract;
  std::unique_ptr<Node> node = entry_->create();
  node->open(params_);
  auto collect = [&](const std::vector<Packet>& emitted) {
    for (std::size_t p = 0; p < emitted.size(); ++p)
      if (!emitted[p].empty()) outputs_[p].push_back(emitted[p]);
  };
  if (contract.isSource()) {
    for (int call = 0; call < maxSourceCalls; ++call) {
      std::vector<Packet> emitted(contract.outputs().size());
      ProcessContext context(contract, params_.nodeName(), call, {}, emitted);
      node->process(context);
      ++processCalls_;
      for (auto& packet : emitted)
        if (!packet.empty()) packet = packet.at(context.timestamp());
      collect(emitted);
      if (context.stopRunRequested()) stopRun_ = context.stopRunRequested();
      if (context.endOfStreamRequested() || stopRun_) break;
    }
  } else {
    for (const auto& [timestamp, slots] : inputs_) {
      std::vector<Packet> emitted(contract.outputs().size());
      ProcessContext context(contract, params_.nodeName(), timestamp, slots, emitted);
      node->process(context);
      ++processCalls_;
      collect(emitted);
      if (context.stopRunRequested()) {
        stopRun_ = context.stopRunRequested();
        break;  // as the runtime: no more frames
      }
    }
  }
  node->close();
}

const std::vector<Packet>& NodeRunner::outputs(const std::string& tag) const {
  const int port = entry_->contract.outputIndex(tag);
  if (port < 0) throw std::invalid_argument(entry_->name + " has no output '" + tag + "'");
  return outputs_[port];
}

std::vector<Timestamp> NodeRunner::timestamps(const std::string& tag) const {
  std::vector<Timestamp> out;
  for (const auto& packet : outputs(tag)) out.push_back(packet.timestamp());
  return out;
}

}  // namespace dde::testing
