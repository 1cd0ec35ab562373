# tiny.yaml: the smallest graph a Tracker runs, for c_api_test.c's 1,000 creations: frames in
# (AppSource), tracks started from them (TrackStart, which loads the face model and the 2D
# landmark regressor: shared with any tracker alive at the time) and handed back (AppSink).
nodes:
  - {name: source, type: AppSource}
  - {name: start, type: TrackStart}
  - {name: sink, type: AppSink}
edges:
  - source.FRAME -> start.FRAME
  - start.TRACKS -> sink.TRACKS
