# The real UW RGB-D Scenes v1 dataset (Lai, Bo, Ren & Fox, ICRA 2011).
# Either point dataset.root at an extracted copy (the folder that contains desk/,
# table/, kitchen_small/, background/ ...), or let the workflow download the archive.
experiment: rgbd-scenes
seed: 0

dataset:
  source: rgbd-scenes
  root: null
  download_dir: resources/rgbd-scenes-v1
  cache_dir: resources/downloads
  archives:
    # The archive name and checksum on the dataset's site were not confirmed: a null
    # sha256 downloads without verification and logs the computed checksum; put it
    # here to verify every later download.
    - url: https://rgbd-dataset.cs.washington.edu/dataset/rgbd-scenes/rgbd-scenes.tar
      sha256: null
  timeout_s: 120
  # The paper's building: 5 rooms, one sequence each, and a corridor with nothing salient.
  room_sequences: [desk_1, desk_2, kitchen_small_1, meeting_small_1, table_1]
  corridor_sequences: [background_1]

# Evaluation masks from each room's .mat boxes (intersected with the depth standing above
# the support plane): a room sequence without its .mat stops the workflow before any job.
# For a recording without labels, `source: segmentation` evaluates against the depth
# segmentation of the held-out frames instead (the report says so on its first page).
groundtruth:
  source: labels

# Camera of the dataset's own tools: f = 570.3 px, centre (320, 240) 1-indexed.
camera:
  fx: 570.3
  fy: 570.3
  cx: 319.5
  cy: 239.5

results:
  # the default experiment's 400 seeds for one row come from the synthetic building's
  # effect size (README, "Whether a verdict depends on the seeds"); on real data
  # every row has simulation.seeds
  claim_seeds: null
