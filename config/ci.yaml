# Small subset that runs the whole DAG in minutes: the CI regression test.
experiment: ci
seed: 0             # perception (segmentation, ground truth), learnability, claims
simulation_seed: 0  # the exploration runs: run k has seed simulation_seed * 100003 + k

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
  max_depth_m: 5.0
  fps: 5.0

# Perception at the CI resolution (160x120 frames).
features:
  width: 160
  superpixels: 150

odometry:
  scale: 1.0

regions:
  per_room: 3
  per_corridor: 2
  eval_frames: 3
  min_train_frames: 3

cache:
  format: mcap

# A short sweep: every strategy and motivation on both graphs, 2 seeds.
simulation:
  seeds: 2
  grid: 12
  # 900 s: with the authors' travel times (8-16 s a move) and R-MAX over 3 frames of a
  # region, 300 s left RND and IAC, and RL-IAC forward and backward, the same runs on the
  # long corridor (no region left R-MAX), which the regression check cannot tell apart
  time_budget_s: 900

planner:
  episodes: 200
  horizon_s: 600

results:
  claim_seeds: null   # the default experiment's row on 400 seeds is not for the CI subset
