// Packets, parameters, naming helpers and the registry.
#include <gtest/gtest.h>

#include "framework/node.h"
#include "framework/packet.h"
#include "framework/text.h"
#include "tests/framework/test_nodes.h"

namespace dde {
namespace {

TEST(Packet, SharesItsPayloadInsteadOfCopying) {
  const std::int64_t before = Packet::liveCount();
  {
    Packet a = Packet::make(test::Image{std::vector<unsigned char>(640 * 480 * 3, 7)}, 5);
    Packet b = a;                  // a fan-out copy
    Packet c = a.at(9);            // the same payload at another timestamp
    EXPECT_EQ(&a.get<test::Image>(), &b.get<test::Image>());
    EXPECT_EQ(&a.get<test::Image>(), &c.get<test::Image>());
    EXPECT_EQ(a.timestamp(), 5);
    EXPECT_EQ(c.timestamp(), 9);
    EXPECT_EQ(Packet::liveCount(), before + 1);
  }
  EXPECT_EQ(Packet::liveCount(), before);
}

TEST(Packet, WrongTypeAndEmptyReadsThrowNamingTheTypes) {
  Packet p = Packet::make(std::int64_t{3}, 0);
  EXPECT_TRUE(p.holds<std::int64_t>());
  EXPECT_EQ(p.typeName(), "Int");
  try {
    (void)p.get<std::string>();
    FAIL() << "no exception";
  } catch (const PacketTypeError& e) {
    EXPECT_STREQ(e.what(), "packet holds Int, read as String");
  }
  Packet empty;
  EXPECT_TRUE(empty.empty());
  EXPECT_THROW((void)empty.get<std::int64_t>(), PacketTypeError);
  EXPECT_EQ(empty.describe(), "empty");
}

TEST(Packet, TypesDeclaredOutsideTheFrameworkHaveNamesAndDescriptions) {
  Packet point = Packet::make(test::Point{1, 2}, 0);
  EXPECT_EQ(point.typeName(), "TestPoint");
  EXPECT_EQ(point.describe(), "(1, 2)");  // its operator<<
  EXPECT_EQ(Packet::make(test::Opaque{4}, 0).describe(), "<TestOpaque>");
  EXPECT_EQ(Packet::make(std::string("hi"), 0).describe(), "hi");
  EXPECT_NE(&packetType<test::Point>(), &packetType<test::Opaque>());
}

TEST(Params, ParseEachTypeAndSayWhatWasExpected) {
  std::string expected;
  EXPECT_EQ(parseParamValue("42", ParamType::Int), ParamValue(std::int64_t{42}));
  EXPECT_EQ(parseParamValue("-7", ParamType::Int), ParamValue(std::int64_t{-7}));
  EXPECT_FALSE(parseParamValue("4.5", ParamType::Int, &expected));
  EXPECT_EQ(expected, "an integer");
  EXPECT_EQ(parseParamValue("2.5", ParamType::Double), ParamValue(2.5));
  EXPECT_EQ(parseParamValue("3", ParamType::Double), ParamValue(3.0));
  EXPECT_FALSE(parseParamValue("fast", ParamType::Double, &expected));
  EXPECT_EQ(expected, "a number");
  EXPECT_EQ(parseParamValue("true", ParamType::Bool), ParamValue(true));
  EXPECT_FALSE(parseParamValue("maybe", ParamType::Bool, &expected));
  EXPECT_EQ(expected, "true or false");
  EXPECT_EQ(parseParamValue("any text", ParamType::String), ParamValue(std::string("any text")));
}

TEST(Params, NodeParamsReadByTypeAndRejectUndeclaredKeys) {
  NodeParams params("n", "T", {{"count", std::int64_t{3}}, {"rate", 2.5}});
  EXPECT_EQ(params.get<int>("count"), 3);
  EXPECT_DOUBLE_EQ(params.get<double>("rate"), 2.5);
  EXPECT_THROW((void)params.get<double>("count"), std::invalid_argument);
  EXPECT_THROW((void)params.get<int>("missing"), std::invalid_argument);
}

TEST(Text, JsonStringEscapesQuotesBackslashesAndControlCharacters) {
  EXPECT_EQ(dde::text::jsonString("plain"), "\"plain\"");
  EXPECT_EQ(dde::text::jsonString("a \"b\" c\\d"), "\"a \\\"b\\\" c\\\\d\"");
  EXPECT_EQ(dde::text::jsonString("line\nnext\ttab"), "\"line\\nnext tab\"");
}

TEST(Text, NamingRulesAndDidYouMean) {
  EXPECT_TRUE(text::isUpperCamel("PassThrough"));
  EXPECT_FALSE(text::isUpperCamel("pass_through"));
  EXPECT_TRUE(text::isUpperSnake("FACE_TRACK"));
  EXPECT_FALSE(text::isUpperSnake("Out"));
  EXPECT_TRUE(text::isSnakeCase("delay_ms"));
  EXPECT_FALSE(text::isSnakeCase("delayMs"));
  EXPECT_EQ(text::editDistance("Sleeep", "Sleep"), 1u);
  EXPECT_EQ(text::editDistance("Prnit", "print"), 1u);  // a swap, case ignored
  EXPECT_EQ(text::didYouMean("Prnit", {"Count", "Counter", "Print"}), " (did you mean 'Print'?)");
  EXPECT_EQ(text::didYouMean("Countre", {"Count", "Counter", "Print"}), " (did you mean 'Counter'?)");
  EXPECT_EQ(text::didYouMean("xyz", {"Count", "Counter"}), "");
}

TEST(Registry, BuiltInNodesAreRegisteredWithTheirContracts) {
  const auto& registry = NodeRegistry::instance();
  for (const char* name : {"Add", "Count", "Counter", "FailAfter", "PassThrough", "Print", "Sleep", "ToText"})
    EXPECT_NE(registry.find(name), nullptr) << name;
  const auto* counter = registry.find("Counter");
  ASSERT_NE(counter, nullptr);
  EXPECT_TRUE(counter->contract.isSource());
  EXPECT_EQ(counter->contract.outputs().at(0).tag, "OUT");
  EXPECT_EQ(counter->contract.outputs().at(0).type, &packetType<std::int64_t>());
  const ParamSpec* count = counter->contract.findParam("count");
  ASSERT_NE(count, nullptr);
  EXPECT_EQ(count->type, ParamType::Int);
  EXPECT_EQ(count->defaultValue, ParamValue(std::int64_t{10}));
  EXPECT_FALSE(count->doc.empty());
  EXPECT_EQ(registry.find("Sleep")->contract.concurrency(), Concurrency::Parallel);
  EXPECT_EQ(registry.find("Print")->contract.concurrency(), Concurrency::Serial);
  EXPECT_FALSE(registry.find("FailAfter")->contract.findParam("after")->defaultValue.has_value());
}

}  // namespace
}  // namespace dde
