// Graph loading and validation: every error, with its exact text and position.
#include <gtest/gtest.h>

#include "framework/graph.h"
#include "tests/framework/test_helpers.h"

namespace dde {
namespace {

using test::errorLines;
using test::TempDir;
using Lines = std::vector<std::string>;

TEST(Validation, BrokenExampleReportsEveryMistakeWithItsPosition) {
  const auto result = loadGraph("graphs/broken_example.yaml");
  const Lines expected{
      "graphs/broken_example.yaml:5:51: parameter 'count' of node 'source' (Counter) expects an integer, got 'many'",
      "graphs/broken_example.yaml:6:24: unknown node type 'Sleeep' (did you mean 'Sleep'?) (see 'dde nodes')",
      "graphs/broken_example.yaml:7:38: node 'step' (Add) has no parameter 'amout' (did you mean 'amount'?); it takes amount",
      "graphs/broken_example.yaml:8:12: duplicate node name 'step' (first defined at line 7)",
      "graphs/broken_example.yaml:11:12: node 'broken' (FailAfter) is missing required parameter 'after' (Int: packets "
      "forwarded before process() throws)",
      "graphs/broken_example.yaml:12:12: input lonely.IN (Any) has no producer",
      "graphs/broken_example.yaml:15:28: cannot read included graph 'graphs/subgraphs/missing.yaml': no such file",
      "graphs/broken_example.yaml:17:12: node 'source' (Counter) has no output 'OUTT' (did you mean 'OUT'?); its outputs: OUT",
      "graphs/broken_example.yaml:20:5: type mismatch: text.OUT produces String but again.IN expects Int",
      "graphs/broken_example.yaml:21:17: unknown node 'sikn' in edge",
      "graphs/broken_example.yaml:23:5: cycle ping -> pong -> ping is not marked as a back edge (write one of its edges as "
      "'back: a.OUT -> b.IN')",
  };
  EXPECT_EQ(errorLines(result, ""), expected);
}

TEST(Validation, ExampleGraphIsValid) {
  const auto result = loadGraph("graphs/example.yaml");
  EXPECT_EQ(errorLines(result, ""), Lines{});
  EXPECT_EQ(result.graph.nodes.size(), 8u);
  EXPECT_EQ(result.graph.maxInFlight, 8);
  EXPECT_GE(result.graph.findNode("stage2/offset"), 0);
}

TEST(Validation, UnreadableFileAndSyntaxErrorsHavePositions) {
  TempDir dir;
  EXPECT_EQ(errorLines(loadGraph(dir.path() / "nope.yaml"), dir.path()), Lines{"nope.yaml:1:1: cannot read graph file: no such file"});
  EXPECT_EQ(errorLines(loadGraph(dir.path()), dir.path().parent_path()),
            Lines{dir.path().filename().string() + ":1:1: cannot read graph file: it is not a readable file"});
  const auto bad = dir.write("bad.yaml", "nodes:\n  - {name: a, type: Counter\n");
  const auto lines = errorLines(loadGraph(bad), dir.path());
  ASSERT_EQ(lines.size(), 1u);
  EXPECT_EQ(lines[0].rfind("bad.yaml:3:1: YAML syntax error: ", 0), 0u) << lines[0];
}

TEST(Validation, StructureMistakes) {
  TempDir dir;
  const auto file = dir.write("g.yaml",
                              "nodez: []\n"
                              "max_in_flight: 0\n"
                              "nodes:\n"
                              "  - {name: Source, type: Counter}\n"
                              "  - {name: src, type: Counter, colour: red}\n"
                              "  - {name: src2, type: Counter}\n"
                              "  - {name: a, type: Add, concurrency: 0}\n"
                              "  - {name: p, type: Print, concurrency: 2}\n"
                              "  - {name: q, type: Print, queue: 3}\n"
                              "edges:\n"
                              "  - src.OUT => a.IN\n"
                              "  - {back: src.OUT -> p.IN, extra: 1}\n"
                              "  - src.OUT -> q.IN\n"
                              "  - src2.OUT -> q.IN\n");
  const Lines expected{
      "g.yaml:1:1: unknown key 'nodez' (did you mean 'nodes'?); a graph has nodes, edges, max_in_flight, feedback_delay, inputs, outputs",
      "g.yaml:2:16: max_in_flight must be a positive integer",
      "g.yaml:4:12: node name 'Source' must be snake_case (lower-case letters, digits, '_')",
      "g.yaml:5:32: unknown node key 'colour'",
      "g.yaml:6:12: node 'src2' is a second source; a graph runs from one source (the first is 'src')",
      "g.yaml:7:12: input a.IN (Int) has no producer",  // its edge is malformed
      "g.yaml:7:39: 'concurrency' of node 'a' must be an integer >= 1",
      "g.yaml:8:12: input p.IN (Any) has no producer",  // its edge is malformed
      "g.yaml:8:41: node 'p' (Print) is serial; its concurrency can only be 1",
      "g.yaml:9:35: 'queue' applies only to async nodes; node 'q' is not async",
      "g.yaml:11:5: edge 'src.OUT => a.IN' must look like 'node.OUTPUT -> node.INPUT'",
      "g.yaml:12:5: an edge is 'a.OUT -> b.IN', 'back: a.OUT -> b.IN' or 'loop: a.OUT -> b.IN'",
      "g.yaml:14:5: input q.IN already has a producer (edge at line 13)",
  };
  EXPECT_EQ(errorLines(loadGraph(file), dir.path()), expected);
}

TEST(Validation, BackEdgesBreakCyclesAndAsyncOutputsMustBeBackEdges) {
  TempDir dir;
  // src -> fb -> sink, fb -> slow (async), and LAST_EDGE to close the loop.
  const auto graphWith = [&](const std::string& name, const std::string& lastEdge) {
    return dir.write(name,
                     "nodes:\n"
                     "  - {name: src, type: Counter}\n"
                     "  - {name: fb, type: TestFeedback}\n"
                     "  - {name: slow, type: Sleep, async: true}\n"
                     "  - {name: sink, type: Count}\n"
                     "edges:\n"
                     "  - src.OUT -> fb.IN\n"
                     "  - fb.OUT -> sink.IN\n"
                     "  - fb.OUT -> slow.IN\n"
                     "  - " + lastEdge + "\n");
  };
  const auto loaded = loadGraph(graphWith("good.yaml", "back: slow.OUT -> fb.FEEDBACK"));
  EXPECT_EQ(errorLines(loaded, dir.path()), Lines{});
  ASSERT_EQ(loaded.graph.edges.size(), 4u);
  EXPECT_TRUE(loaded.graph.edges[3].back);

  EXPECT_EQ(errorLines(loadGraph(graphWith("bad.yaml", "slow.OUT -> fb.FEEDBACK")), dir.path()),
            Lines{"bad.yaml:10:5: edge from async node 'slow' must be a back edge ('back: ...'): async outputs arrive at "
                  "their own pace"});
  EXPECT_EQ(errorLines(loadGraph(graphWith("loop.yaml", "loop: slow.OUT -> fb.FEEDBACK")), dir.path()),
            Lines{"loop.yaml:10:11: loop edge from async node 'slow': a loop waits for the previous frame's value, an "
                  "async node's results take a back edge"});
  const auto looped = loadGraph(graphWith("self.yaml", "loop: fb.OUT -> fb.FEEDBACK"));
  ASSERT_EQ(errorLines(looped, dir.path()), Lines{});
  EXPECT_TRUE(looped.graph.edges[3].back && looped.graph.edges[3].loop);
  EXPECT_NE(toDot(looped.graph).find("style=dotted"), std::string::npos);

  const auto cycle = dir.write("cycle.yaml",
                               "nodes:\n"
                               "  - {name: src, type: Counter}\n"
                               "  - {name: a, type: TestSum}\n"
                               "  - {name: b, type: Add}\n"
                               "edges:\n"
                               "  - src.OUT -> a.A\n"
                               "  - a.OUT -> b.IN\n"
                               "  - b.OUT -> a.B\n");
  EXPECT_EQ(errorLines(loadGraph(cycle), dir.path()),
            Lines{"cycle.yaml:8:5: cycle a -> b -> a is not marked as a back edge (write one of its edges as 'back: a.OUT -> "
                  "b.IN')"});
}

TEST(Validation, CustomPacketTypesAreCheckedAcrossEdges) {
  TempDir dir;
  const auto file = dir.write("g.yaml",
                              "nodes:\n"
                              "  - {name: points, type: TestPointSource}\n"
                              "  - {name: sink, type: TestPointSink}\n"
                              "  - {name: add, type: Add}\n"
                              "  - {name: relay, type: PassThrough}\n"
                              "edges:\n"
                              "  - points.OUT -> relay.IN\n"   // Any accepts everything
                              "  - relay.OUT -> sink.IN\n"     // and feeds everything
                              "  - \"points.OUT -> add.IN\"\n");
  EXPECT_EQ(errorLines(loadGraph(file), dir.path()),
            Lines{"g.yaml:9:6: type mismatch: points.OUT produces TestPoint but add.IN expects Int"});
}

TEST(Validation, UnknownPortsAndNodesSuggestTheClosestName) {
  TempDir dir;
  const auto file = dir.write("g.yaml",
                              "nodes:\n"
                              "  - {name: source, type: Counter}\n"
                              "  - {name: sink, type: Count}\n"
                              "edges:\n"
                              "  - source.OUT -> sink.INN\n"
                              "  - sourse.OUT -> sink.IN\n");
  EXPECT_EQ(errorLines(loadGraph(file), dir.path()),
            (Lines{"g.yaml:5:24: node 'sink' (Count) has no input 'INN' (did you mean 'IN'?); its inputs: IN",
                   "g.yaml:6:5: unknown node 'sourse' in edge (did you mean 'source'?)"}));
}

TEST(Validation, IncludesNameInnerNodesAndTakeParameters) {
  TempDir dir;
  dir.write("sub/stage.yaml",
            "inputs: {IN: [first.IN, second.IN]}\n"
            "outputs: {OUT: first.OUT}\n"
            "nodes:\n"
            "  - {name: first, type: Add, params: {amount: 1}}\n"
            "  - {name: second, type: Count, params: {print: false}}\n");
  const auto file = dir.write("g.yaml",
                              "nodes:\n"
                              "  - {name: src, type: Counter}\n"
                              "  - {name: s1, include: sub/stage.yaml, params: {first.amount: 5}}\n"
                              "  - {name: s2, include: sub/stage.yaml}\n"
                              "  - {name: sink, type: Count}\n"
                              "edges:\n"
                              "  - src.OUT -> s1.IN\n"
                              "  - s1.OUT -> s2.IN\n"
                              "  - s2.OUT -> sink.IN\n");
  const auto loaded = loadGraph(file, {"s2/first.amount=9"});
  ASSERT_EQ(errorLines(loaded, dir.path()), Lines{});
  const GraphSpec& graph = loaded.graph;
  ASSERT_EQ(graph.nodes.size(), 6u);
  EXPECT_EQ(graph.nodes[graph.findNode("s1/first")].params.get<int>("amount"), 5);  // the include's params
  EXPECT_EQ(graph.nodes[graph.findNode("s2/first")].params.get<int>("amount"), 9);  // --set wins
  EXPECT_EQ(graph.edges.size(), 5u);  // IN fans out to first and second in both copies

  const auto broken = dir.write("broken.yaml",
                                "nodes:\n"
                                "  - {name: src, type: Counter}\n"
                                "  - {name: s1, include: sub/stage.yaml, params: {first.amont: 5, amount: 1}}\n"
                                "edges:\n"
                                "  - src.OUT -> s1.INPUT\n");
  EXPECT_EQ(errorLines(loadGraph(broken), dir.path()),
            (Lines{"broken.yaml:3:56: node 's1/first' (Add) has no parameter 'amont' (did you mean 'amount'?); it takes amount",
                   "broken.yaml:3:66: include parameter 'amount' must be written 'inner_node.param'",
                   "broken.yaml:5:19: subgraph 's1' has no input 'INPUT'; it has: IN"}));
}

TEST(Validation, IncludeCyclesAndErrorsInsideIncludesAreReportedInTheirFile) {
  TempDir dir;
  dir.write("loop.yaml", "nodes:\n  - {name: again, include: loop.yaml}\n");
  dir.write("inner.yaml", "nodes:\n  - {name: x, type: Ad}\n");
  const auto file = dir.write("g.yaml",
                              "nodes:\n"
                              "  - {name: src, type: Counter}\n"
                              "  - {name: l, include: loop.yaml}\n"
                              "  - {name: i, include: inner.yaml}\n");
  EXPECT_EQ(errorLines(loadGraph(file), dir.path()),
            (Lines{"loop.yaml:2:28: include cycle: '" + (dir.path() / "loop.yaml").string() + "' includes itself",
                   "inner.yaml:2:21: unknown node type 'Ad' (did you mean 'Add'?) (see 'dde nodes')"}));
}

TEST(Validation, SetOverridesAndTheirErrors) {
  TempDir dir;
  const auto file = dir.write("g.yaml",
                              "nodes:\n"
                              "  - {name: source, type: Counter, params: {count: 5}}\n"
                              "  - {name: sink, type: Count}\n"
                              "edges:\n"
                              "  - source.OUT -> sink.IN\n");
  const auto ok = loadGraph(file, {"source.count=50", "source.rate=2.5", "sink.print=false"});
  ASSERT_TRUE(ok.ok());
  const auto& params = ok.graph.nodes[ok.graph.findNode("source")].params;
  EXPECT_EQ(params.get<int>("count"), 50);
  EXPECT_DOUBLE_EQ(params.get<double>("rate"), 2.5);
  EXPECT_FALSE(ok.graph.nodes[ok.graph.findNode("sink")].params.get<bool>("print"));

  const auto bad = loadGraph(file, {"source.cont=3", "source.count=lots", "sinc.print=true", "source", "sink.print=maybe"});
  EXPECT_EQ(errorLines(bad, dir.path()),
            (Lines{"--set source: expected NODE.PARAM=VALUE, max_in_flight=N or feedback_delay=N",
                   "--set source.cont=3: node 'source' (Counter) has no parameter 'cont' (did you mean 'count'?); it takes "
                   "count, rate, start",
                   "--set source.count=lots: parameter 'count' of node 'source' (Counter) expects an integer, got 'lots'",
                   "--set sinc.print=true: no node named 'sinc' (did you mean 'sink'?)",
                   "--set sink.print=maybe: parameter 'print' of node 'sink' (Count) expects true or false, got 'maybe'"}));
}

TEST(Validation, ParameterRangesAndChoicesAreCheckedWhereTheValueIs) {
  TempDir dir;
  const auto file = dir.write("g.yaml",
                              "nodes:\n"
                              "  - {name: source, type: Counter, params: {count: -5}}\n"
                              "  - {name: boom, type: FailAfter, params: {after: 1, phase: later}}\n"
                              "edges:\n"
                              "  - source.OUT -> boom.IN\n");
  EXPECT_EQ(errorLines(loadGraph(file), dir.path()),
            (Lines{"g.yaml:2:51: parameter 'count' of node 'source' (Counter) expects a value >= 0, got -5",
                   "g.yaml:3:61: parameter 'phase' of node 'boom' (FailAfter) expects one of open, process, close, got 'later'"}));
  EXPECT_EQ(errorLines(loadGraph(file, {"source.count=3", "boom.phase=open", "boom.after=-1"}), dir.path()),
            Lines{"--set boom.after=-1: parameter 'after' of node 'boom' (FailAfter) expects a value >= 0, got -1"});
}

TEST(Validation, GraphLevelKeysComeFromTheFileOrFromSet) {
  TempDir dir;
  const auto file = dir.write("g.yaml",
                              "max_in_flight: 3\n"
                              "feedback_delay: 5\n"
                              "nodes:\n"
                              "  - {name: source, type: Counter, params: {count: 5}}\n"
                              "  - {name: sink, type: Count}\n"
                              "edges:\n"
                              "  - source.OUT -> sink.IN\n");
  const auto fromFile = loadGraph(file);
  ASSERT_TRUE(fromFile.ok());
  EXPECT_EQ(fromFile.graph.maxInFlight, 3);
  EXPECT_EQ(fromFile.graph.feedbackDelay, 5);
  const auto fromSet = loadGraph(file, {"feedback_delay=0", "max_in_flight=8"});
  ASSERT_TRUE(fromSet.ok());
  EXPECT_EQ(fromSet.graph.maxInFlight, 8);
  EXPECT_EQ(fromSet.graph.feedbackDelay, 0);
  const auto bad = loadGraph(file, {"feedback_delay=-1", "max_in_flight=0", "max_inflight=2"});
  EXPECT_EQ(errorLines(bad, dir.path()),
            (Lines{"--set feedback_delay=-1: feedback_delay expects an integer in [0, 100000]",
                   "--set max_in_flight=0: max_in_flight expects an integer in [1, 100000]",
                   "--set max_inflight=2: expected NODE.PARAM=VALUE, max_in_flight=N or feedback_delay=N"}));
  const auto badFile = dir.write("bad.yaml",
                                 "feedback_delay: soon\n"
                                 "nodes:\n"
                                 "  - {name: source, type: Counter, params: {count: 5}}\n");
  const auto lines = errorLines(loadGraph(badFile), dir.path());
  ASSERT_FALSE(lines.empty());
  EXPECT_EQ(lines.front(), "bad.yaml:1:17: feedback_delay must be an integer in [0, 100000] (frames; 0: the latest value)");
}

TEST(Validation, DotShowsNodesEdgesBackEdgesAndClusters) {
  const auto loaded = loadGraph("graphs/example.yaml");
  ASSERT_TRUE(loaded.ok());
  const std::string dot = toDot(loaded.graph);
  EXPECT_EQ(dot.rfind("digraph \"example\" {", 0), 0u);
  EXPECT_NE(dot.find("\"source\" -> \"stage1/work\" [label=\"OUT -> IN\"];"), std::string::npos) << dot;
  EXPECT_NE(dot.find("\"learn\" -> \"print\" [label=\"OUT -> LATEST\", style=dashed, constraint=false];"), std::string::npos);
  EXPECT_NE(dot.find("subgraph \"cluster_stage1\""), std::string::npos);
  EXPECT_NE(dot.find("\"learn\" [label=\"learn\\nSleep (async)\", style=\"rounded,dashed\"];"), std::string::npos);
}

}  // namespace
}  // namespace dde
