# graphs/example.yaml: the framework's demo graph (the main job until the face tracker
# lands). It counts to 200 at 200 per second (one second of stream), passes every number
# through two copies of a reusable stage (parallel work, so packets finish out of order,
# then an offset), and prints every 25th result -- in order, because a sequencer restores
# it before the serial Print. Beside the main path, a slow `async` learner sees the
# numbers on its own thread (dropping what it cannot keep up with), and its latest output
# comes back to the printer over a back edge, without ever slowing the main path.
#
#   build/dde run graphs/example.yaml --stats
#   build/dde run graphs/example.yaml --set source.count=1000 --set learn.delay_ms=300
#   build/dde dot graphs/example.yaml | dot -Tsvg > example.svg
max_in_flight: 8                # both stages' parallel work (4 each) kept busy
nodes:
  - {name: source, type: Counter, params: {count: 200, rate: 200}}
  - {name: stage1, include: subgraphs/offset_stage.yaml}
  - {name: stage2, include: subgraphs/offset_stage.yaml, params: {offset.amount: 1000000}}
  - {name: learn, type: Sleep, async: true, queue: 2, params: {delay_ms: 100}}
  - {name: print, type: Print, params: {every: 25}}
  - {name: count, type: Count, params: {expect: 200}}
edges:
  - source.OUT -> stage1.IN
  - stage1.OUT -> stage2.IN
  - stage2.OUT -> print.IN
  - stage2.OUT -> count.IN
  - stage1.OUT -> learn.IN
  - back: learn.OUT -> print.LATEST
