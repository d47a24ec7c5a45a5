# Small subset that runs the whole DAG in minutes: the CI regression test.
experiment: ci
seed: 0

dataset:
  source: synthetic

synthetic:
  seed: 0
  rooms: 3
  frames_per_room: 24
  corridor_sequences: 1
  frames_per_corridor: 16
  width: 160
  height: 120
  max_depth_m: 4.0
  fps: 5.0
