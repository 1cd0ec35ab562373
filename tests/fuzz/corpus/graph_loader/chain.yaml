max_in_flight: 2
nodes:
  - {name: source, type: Counter, params: {count: 5, rate: 0}}
  - {name: work, type: Sleep, concurrency: 1, params: {delay_ms: 1}}
  - {name: sub, include: sub.yaml}
  - {name: learn, type: PassThrough, async: true, queue: 2}
  - {name: sink, type: Print, params: {every: 2, prefix: x}}
edges:
  - source.OUT -> work.IN
  - work.OUT -> sub.IN
  - sub.OUT -> sink.IN
  - sub.OUT -> learn.IN
