# graphs/broken_example.yaml: a graph full of deliberate mistakes, to show what
# `dde validate` reports (every error, as file:line:column: message).
# tests/framework/validation_test.cpp asserts the exact output: do not fix it.
nodes:
  - {name: source, type: Counter, params: {count: many}}
  - {name: slow, type: Sleeep}
  - {name: step, type: Add, params: {amout: 2}}
  - {name: step, type: PassThrough}
  - {name: text, type: ToText}
  - {name: again, type: Add}
  - {name: broken, type: FailAfter}
  - {name: lonely, type: Print}
  - {name: ping, type: PassThrough}
  - {name: pong, type: PassThrough}
  - {name: piece, include: subgraphs/missing.yaml}
edges:
  - source.OUTT -> broken.IN
  - source.OUT -> step.IN
  - source.OUT -> text.IN
  - text.OUT -> again.IN
  - step.OUT -> sikn.IN
  - ping.OUT -> pong.IN
  - pong.OUT -> ping.IN
