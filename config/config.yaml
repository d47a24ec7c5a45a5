# Default experiment: the synthetic building at the paper's scale.
# Every key is documented in config/README.md; defaults live in
# workflow/schemas/config.schema.yaml.
experiment: default
seed: 0             # perception (segmentation, ground truth), learnability, claims
simulation_seed: 0  # the exploration runs: run k has seed simulation_seed * 100003 + k

dataset:
  source: synthetic

synthetic:
  seed: 0
  rooms: 5               # the paper's building has 5 rooms
  frames_per_room: 180   # RGB-D Scenes v1 sequences have 98-228 frames
  corridor_sequences: 2
  frames_per_corridor: 120
  width: 640
  height: 480
  max_depth_m: 5.0
  fps: 5.0

results:
  # One paper row graded on more seeds than simulation.seeds (20): RL-IAC backward is
  # about 2 % worse than forward on the short corridor, too small an effect for 20
  # seeds to resolve, so that row's verdict changed with the seed offset. 400 seeds,
  # with the paired bootstrap (results.pairing: seed), give it 88 % power at Holm's
  # strictest level over the 15 paper rows for the effect its 1 200 seeds at three
  # offsets measure, -1.7 % (README, "Whether a verdict depends on the seeds"); only its
  # two groups run them (760 more runs).
  claim_seeds:
    fig7-backward-beats-forward: {short: 400}
