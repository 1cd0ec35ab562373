# A reusable stage: some work on each number (parallel, so packets finish out of order),
# then an offset. graphs/example.yaml includes it twice. Its includer sees one input, IN,
# and one output, OUT, and may set inner parameters as `work.delay_ms: 2`.
inputs:
  IN: work.IN
outputs:
  OUT: offset.OUT
nodes:
  - name: work
    type: Sleep
    concurrency: 4              # four packets in the stage at once
    params: {delay_ms: 4, jitter_ms: 4}
  - name: offset
    type: Add
    params: {amount: 1000}
edges:
  - work.OUT -> offset.IN
