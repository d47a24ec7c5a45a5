$schema: "https://json-schema.org/draft/2020-12/schema"
description: >-
  Configuration of the rliac workflow. Every key is documented in config/README.md.
  Defaults live here; unknown keys are refused so that a typo stops the run.
type: object
additionalProperties: false
required: [experiment]
properties:
  experiment:
    type: string
    pattern: "^[A-Za-z0-9][A-Za-z0-9._-]*$"
    maxLength: 100
    description: Name of the experiment; every output goes under results/<experiment>/.
  seed:
    type: integer
    minimum: 0
    default: 0
    description: >-
      Seed of the perception stage's random choices (segmentation and ground-truth
      planes), of the learnability check's frame orders and of the claims' bootstrap.
      The synthetic building, the regions and the exploration runs have their own
      (synthetic.seed, regions.seed, simulation_seed).
  simulation_seed:
    type: integer
    minimum: 0
    default: 0
    description: >-
      Seed of the exploration runs: run k of the sweep (seed<k>.tsv) has the seed
      simulation_seed * 100003 + k (rliac.config.run_seed). Changing it reruns the runs
      and what reads them, not the perception stage.
  dataset:
    type: object
    additionalProperties: false
    default: {}
    properties:
      source:
        type: string
        enum: [synthetic, rgbd-scenes]
        default: synthetic
        description: synthetic = the built-in synthetic building; rgbd-scenes = UW RGB-D Scenes v1.
      root:
        type: [string, "null"]
        default: null
        description: >-
          Folder holding an already extracted RGB-D Scenes v1 copy (the folder that
          contains desk/, table/, ...). Skips the download. Only for source rgbd-scenes.
      download_dir:
        type: string
        default: resources/rgbd-scenes-v1
        description: Where the downloaded dataset is extracted (shared by experiments).
      cache_dir:
        type: string
        default: resources/downloads
        description: Where downloaded archives are kept; a manually downloaded archive put here is used as is.
      archives:
        type: array
        default: []
        items:
          type: object
          additionalProperties: false
          required: [url]
          properties:
            url: {type: string, pattern: "^(https?|file)://"}
            sha256:
              type: [string, "null"]
              pattern: "^[0-9a-f]{64}$"
              default: null
      timeout_s:
        type: number
        exclusiveMinimum: 0
        default: 120
      room_sequences:
        type: [array, "null"]
        items: {type: string, pattern: "^[A-Za-z0-9_]+_[0-9]+$"}
        default: null
        description: >-
          Sequences used as rooms (rgbd-scenes source), e.g. [desk_1, table_1]. For the
          synthetic source they are room1_1 ... roomN_1 and this key must stay null.
      corridor_sequences:
        type: [array, "null"]
        items: {type: string, pattern: "^[A-Za-z0-9_]+_[0-9]+$"}
        default: null
        description: Sequences with nothing salient used as corridor (rgbd-scenes source).
  camera:
    type: [object, "null"]
    additionalProperties: false
    default: null
    description: >-
      Pinhole intrinsics in pixels, principal point 0-indexed. null = the dataset's
      (f = 570.3, centre (319.5, 239.5) at 640x480), scaled to the synthetic resolution.
    required: [fx, fy, cx, cy]
    properties:
      fx: {type: number, exclusiveMinimum: 0}
      fy: {type: number, exclusiveMinimum: 0}
      cx: {type: number, minimum: 0}
      cy: {type: number, minimum: 0}
  synthetic:
    type: object
    additionalProperties: false
    default: {}
    description: The synthetic building (dataset.source = synthetic).
    properties:
      seed:
        type: integer
        minimum: 0
        default: 0
      rooms:
        type: integer
        minimum: 1
        maximum: 26
        default: 5
      frames_per_room:
        type: integer
        minimum: 2
        maximum: 5000
        default: 180
      corridor_sequences:
        type: integer
        minimum: 0
        maximum: 20
        default: 2
      frames_per_corridor:
        type: integer
        minimum: 2
        maximum: 5000
        default: 120
      width:
        type: integer
        minimum: 32
        maximum: 1280
        default: 640
      height:
        type: integer
        minimum: 24
        maximum: 960
        default: 480
      max_depth_m:
        type: number
        exclusiveMinimum: 0.5
        maximum: 10
        default: 5.0
      fps:
        type: number
        exclusiveMinimum: 0
        default: 5.0
  features:
    type: object
    additionalProperties: false
    default: {}
    description: The 39 Make3D-like colour features (rliac.perception.features).
    properties:
      width:
        type: integer
        minimum: 16
        maximum: 1280
        default: 320
        description: Feature-map width in pixels (height keeps the aspect); also the mask resolution.
      superpixels:
        type: integer
        minimum: 4
        maximum: 10000
        default: 350
      offsets_px:
        type: array
        items: {type: integer, minimum: 1}
        minItems: 1
        default: [25, 50, 100]
        description: Neighbour offsets at 320 px width, scaled with the width.
      colour_space:
        type: string
        enum: [lab, rgb, ycrcb]
        default: lab
      method:
        type: string
        enum: [seeds, grid]
        default: seeds
      seeds_iterations:
        type: integer
        minimum: 1
        maximum: 50
        default: 4
      seeds_levels:
        type: integer
        minimum: 1
        maximum: 8
        default: 3
      seeds_prior:
        type: integer
        minimum: 0
        maximum: 5
        default: 2
      seeds_histogram_bins:
        type: integer
        minimum: 2
        maximum: 16
        default: 5
  segmentation:
    type: object
    additionalProperties: false
    default: {}
    description: Three-state depth segmentation (rliac.perception.segmentation).
    properties:
      max_depth_m: {type: number, exclusiveMinimum: 0, default: 3.5}
      min_depth_m: {type: number, minimum: 0, default: 0.4}
      processing_width: {type: integer, minimum: 16, maximum: 1280, default: 160}
      ransac_iterations: {type: integer, minimum: 1, default: 150}
      plane_distance_m: {type: number, exclusiveMinimum: 0, default: 0.012}
      normal_angle_deg: {type: number, exclusiveMinimum: 0, exclusiveMaximum: 90, default: 25.0}
      max_planes: {type: integer, minimum: 1, maximum: 20, default: 4}
      cluster_distance_m: {type: number, exclusiveMinimum: 0, default: 0.02}
      min_diagonal_m: {type: number, minimum: 0, default: 0.05}
      max_diagonal_m: {type: number, exclusiveMinimum: 0, default: 0.85}
      min_height_m: {type: number, minimum: 0, default: 0.025}
      max_height_m: {type: [number, "null"], exclusiveMinimum: 0, default: null}
      border_margin: {type: integer, minimum: 0, default: 1}
      floor_supports_objects: {type: boolean, default: false}
  regions:
    type: object
    additionalProperties: false
    default: {}
    description: Regions from the ground-plane poses (rliac.perception.regions).
    properties:
      per_room: {type: integer, minimum: 1, maximum: 50, default: 6}
      per_corridor: {type: integer, minimum: 1, maximum: 50, default: 4}
      eval_frames: {type: integer, minimum: 1, maximum: 100, default: 10}
      min_train_frames: {type: integer, minimum: 1, default: 3}
      heading_weight_m: {type: number, minimum: 0, default: 0.75}
      seed: {type: integer, minimum: 0, default: 0}
  cache:
    type: object
    additionalProperties: false
    default: {}
    description: Per-sequence caches of frames, masks, poses and features (rliac.formats.cache).
    properties:
      format:
        type: string
        enum: [mcap, npz]
        default: mcap
  odometry:
    type: object
    additionalProperties: false
    default: {}
    description: Frame-to-frame RGB-D odometry (rliac.perception.odometry).
    properties:
      method:
        type: string
        enum: [hybrid, point_to_plane, intensity]
        default: hybrid
      iterations:
        type: array
        items: {type: integer, minimum: 1}
        minItems: 1
        default: [10, 10, 10, 4]
      scale: {type: number, exclusiveMinimum: 0, maximum: 1, default: 1.0}
      depth_max_m: {type: number, exclusiveMinimum: 0, default: 4.0}
      depth_diff_max_m: {type: number, exclusiveMinimum: 0, default: 0.07}
      depth_huber_delta_m: {type: number, exclusiveMinimum: 0, default: 0.05}
      intensity_huber_delta: {type: number, exclusiveMinimum: 0, default: 0.1}
      max_translation_m: {type: number, exclusiveMinimum: 0, default: 0.3}
      max_rotation_deg: {type: number, exclusiveMinimum: 0, default: 15.0}
      min_fitness: {type: number, minimum: 0, maximum: 1, default: 0.5}
      max_inlier_rmse_m: {type: number, exclusiveMinimum: 0, default: 0.03}
      max_intensity_residual: {type: number, exclusiveMinimum: 0, default: 0.12}
      retry_fitness: {type: number, minimum: 0, maximum: 1, default: 0.7}
      retry_intensity_residual: {type: number, exclusiveMinimum: 0, default: 0.05}
      recovery_methods:
        type: array
        items: {type: string, enum: [hybrid, point_to_plane, intensity]}
        default: [point_to_plane, intensity]
      max_skipped_frames: {type: integer, minimum: 0, default: 2}
      threads: {type: integer, minimum: 0, default: 1}
  groundtruth:
    type: object
    additionalProperties: false
    default: {}
    description: Evaluation masks (rliac.perception.jobs.groundtruth_job).
    properties:
      source:
        type: string
        enum: [labels, segmentation]
        default: labels
  simulation:
    type: object
    additionalProperties: false
    default: {}
    description: The sweep of exploration runs (rliac.explore.simulate).
    properties:
      graphs:
        type: array
        items: {type: string, enum: [short, long]}
        minItems: 1
        uniqueItems: true
        default: [short, long]
      seeds:
        type: integer
        minimum: 1
        maximum: 1000
        default: 20
        description: >-
          Runs per strategy, motivation and graph: 20, twice the paper's 10. With the
          former 16 x 16 learning grid no claim's verdict changed between two seed
          offsets at 20 (with 10, one did); with the 12 x 12 grid one did, and the
          default experiment grades that row on 400 seeds (results.claim_seeds; README,
          "Whether a verdict depends on the seeds").
      first_seed:
        type: integer
        minimum: 0
        maximum: 99000
        default: 0
        description: >-
          The number of the sweep's first seed: its runs are those of seeds first_seed ..
          first_seed + seeds - 1 (run k has seed simulation_seed * 100003 + k, whatever
          first_seed), and the claims, figures and summary read those (the rows of
          results.claim_seeds too, from first_seed). A scenario that sets only it grades
          the same configuration on other runs of the base sweep, with none of its own
          (config/ablation.yaml's other_seeds: seeds 10-19).
      strategies:
        type: array
        items: {type: string, pattern: "^[a-z][a-z0-9_]*$"}
        uniqueItems: true
        default: [rnd, iac, rnd_learn, rliac_forward, rliac_backward, rliac_time_aware]
      motivations:
        type: array
        items: {type: string, pattern: "^[a-z][a-z0-9_]*$"}
        uniqueItems: true
        default: [progress, error, novelty, uncertainty]
      motivation_strategy: {type: string, default: rliac_backward}
      grid:
        type: integer
        minimum: 2
        maximum: 128
        default: 12
        description: >-
          R: the learning samples of a frame are its features and labels at the centres
          of an R x R grid; 12 as in the authors' run on RGB-D Scenes (the paper does not
          state it).
      time_budget_s: {type: number, exclusiveMinimum: 0, default: 3000}
      epsilon: {type: number, minimum: 0, maximum: 1, default: 0.1}
      epsilon_move: {type: string, enum: [action, trip], default: action}
      iac_epsilon: {type: number, minimum: 0, maximum: 1, default: 0.0}
      learn_grabs: {type: string, enum: [position, fresh, authors], default: position}
      learn_time_s: {type: number, exclusiveMinimum: 0, default: 1.0}
      max_actions: {type: integer, minimum: 1, default: 200000}
      travel_times:
        type: string
        enum: [kinds, distance]
        default: kinds
        description: >-
          What a move costs in the runs: a time per kind of move (kinds: move_time_s, by
          default the authors' region_map.dat, the paper's Fig. 4 building), or the
          navigation graph's centroid distance over the speed (distance; rliac.explore.travel).
      move_time_s:
        type: object
        additionalProperties: false
        default: {room: 8.0, door: 16.0, corridor: 14.0, stay: 4.0}
        description: >-
          Seconds per kind of move with travel_times kinds: room (inside a room), door
          (room to room, room to corridor), corridor (along it), stay (and moves that are
          not allowed); the authors' medians 8, 16, 14 (theirs 12-16) and 4.
        properties:
          room: {type: number, exclusiveMinimum: 0, default: 8.0}
          door: {type: number, exclusiveMinimum: 0, default: 16.0}
          corridor: {type: number, exclusiveMinimum: 0, default: 14.0}
          stay: {type: number, exclusiveMinimum: 0, default: 4.0}
      travel_scale:
        type: number
        exclusiveMinimum: 0
        default: 1.0
        description: >-
          Every move's time (stay included, learn not) is multiplied by it: the
          travel-cost sweep (config/ablation.yaml's travel_x*).
  learner:
    type: object
    additionalProperties: false
    default: {}
    description: The online random forest of each room (rliac.explore.learner).
    properties:
      n_estimators: {type: integer, minimum: 1, default: 30}
      max_depth: {type: integer, minimum: 1, default: 10}
      max_features: {type: [integer, "null"], minimum: 1, default: null}
      min_samples_split: {type: integer, minimum: 2, default: 10}
      trees_per_update: {type: integer, minimum: 1, default: 4}
      subsample: {type: number, exclusiveMinimum: 0, maximum: 1, default: 0.8}
      buffer_size: {type: [integer, "null"], minimum: 1, default: null}
      one_class_start: {type: string, enum: [wait, train], default: wait}
      tree: {type: string, enum: [hist, random, extra], default: hist}
      vote_cache: {type: integer, minimum: 0, default: 64}
  progress:
    type: object
    additionalProperties: false
    default: {}
    description: Meta-learners and learning progress (rliac.explore.progress).
    properties:
      variant: {type: string, enum: [paper, authors], default: paper}
      tau: {type: [integer, "null"], minimum: 2, default: null}
      history_size: {type: integer, minimum: 1, default: 10}
      rmax_samples:
        type: integer
        minimum: 0
        default: 3
        description: >-
          A region learnt fewer times than this has its progress forced to rmax_lp
          (R-MAX: "less than three samples collected in that region"); the authors'
          code ends it after 2.
      sign:
        type: string
        enum: [absolute, signed, clamped]
        default: absolute
        description: >-
          The progress reward of a negative learning progress: |LP| (absolute, the
          authors' code), LP (signed, the paper's Eq. 5 read literally: once every LP
          is <= 0 the robot never learns again) or max(LP, 0) (clamped).
      rmax_lp: {type: [number, "null"], default: null}
      uncertainty: {type: string, enum: [authors, paper], default: authors}
      undefined_f1: {type: string, enum: [zero, repeat], default: zero}
  planner:
    type: object
    additionalProperties: false
    default: {}
    description: The Q-learning planner of RL-IAC (rliac.explore.planner).
    properties:
      mode:
        type: string
        enum: [paper, exact]
        default: paper
        description: >-
          How the paper's planner is computed: simulated episodes (paper) or the fixed
          point of the same equations (exact). The time-aware planner is the strategy
          rliac_time_aware, not a mode.
      episodes: {type: integer, minimum: 1, default: 1000}
      horizon_s: {type: number, exclusiveMinimum: 0, default: 3600.0}
      gamma: {type: number, minimum: 0, exclusiveMaximum: 1, default: 0.1}
      gamma_per_s: {type: number, minimum: 0, exclusiveMaximum: 1, default: 0.9}
      behaviour: {type: string, enum: [uniform, epsilon_greedy], default: uniform}
      epsilon_behaviour: {type: number, minimum: 0, maximum: 1, default: 1.0}
      max_steps_per_episode: {type: [integer, "null"], minimum: 1, default: null}
      ties:
        type: string
        enum: [random, first]
        default: random
        description: >-
          How the greedy action breaks a tie: uniformly at random from the run's seeded
          stream (random, as the authors' code does with its noise), or learn then the
          lowest action index (first), which takes 'up' for ever once every move ties.
  building:
    type: object
    additionalProperties: false
    default: {}
    description: The building laid out from the sequences (rliac.building).
    properties:
      rooms:
        type: [array, "null"]
        default: null
        items:
          type: object
          additionalProperties: false
          required: [sequence, cell]
          properties:
            sequence: {type: string}
            cell:
              type: array
              items: {type: integer}
              minItems: 2
              maxItems: 2
            name: {type: string}
      doors:
        type: [array, "null"]
        default: null
        items:
          type: array
          items: {type: string}
          minItems: 2
          maxItems: 2
      room_size_m: {type: number, exclusiveMinimum: 0, default: 4.0}
      fill: {type: number, exclusiveMinimum: 0, maximum: 1, default: 0.8}
      speed_m_s: {type: number, exclusiveMinimum: 0, default: 0.25}
      stay_distance_m: {type: number, exclusiveMinimum: 0, default: 1.0}
      corridor:
        type: object
        additionalProperties: false
        default: {}
        properties:
          width_m: {type: number, exclusiveMinimum: 0, default: 2.0}
          short_nodes: {type: integer, minimum: 1, default: 2}
          long_fraction: {type: number, exclusiveMinimum: 0, exclusiveMaximum: 1, default: 0.5}
          long_spacing_m: {type: number, exclusiveMinimum: 0, default: 1.0}
  results:
    type: object
    additionalProperties: false
    default: {}
    description: Figures 6-9, the summary and the claims tables (rliac.analysis).
    properties:
      grid_s: {type: number, exclusiveMinimum: 0, default: 10.0}
      error_threshold:
        type: object
        additionalProperties: false
        default: {}
        properties:
          short: {type: number, minimum: 0, maximum: 1, default: 0.5}
          long: {type: number, minimum: 0, maximum: 1, default: 0.5}
      overall_error: {type: string, enum: [error, error_all_frames], default: error}
      alpha: {type: number, exclusiveMinimum: 0, exclusiveMaximum: 0.5, default: 0.05}
      equivalence_margin: {type: number, exclusiveMinimum: 0, exclusiveMaximum: 1, default: 0.1}
      min_seeds: {type: integer, minimum: 2, default: 5}
      multiple_testing:
        type: string
        enum: [holm, none]
        default: holm
        description: >-
          The correction of the claims' verdicts for the number of rows: holm (Holm's
          step-down correction within each scope, paper and extension), or none (each row
          on its own, at alpha per direction).
      pairing:
        type: string
        enum: [seed, none]
        default: seed
        description: >-
          How the bootstrap resamples the groups a claim compares: seed (a paired
          bootstrap: the seeds the groups share are drawn together, since the runs of
          one seed share its random streams and their errors are correlated), or none
          (each group resampled on its own). Only the claims read it.
      interval:
        type: string
        enum: [expanded, percentile]
        default: expanded
        description: >-
          How the bootstrap distribution gives the claims' p-values and intervals:
          expanded (the percentile bootstrap widened for small samples, Hesterberg's
          expanded percentile: for a mean of normal values exactly the t-test), or
          percentile (the plain percentile bootstrap, liberal with few seeds). Only the
          claims read it.
      claim_seeds:
        type: [object, "null"]
        default: {}
        description: >-
          Claim rows graded on a number of seeds of their own instead of simulation.seeds:
          claim id -> seeds (every graph of the claim) or claim id -> {graph: seeds}; null
          or {}: none. The sweep runs the further seeds of the groups such a row compares
          (and only those); the other rows, the figures and the summary keep
          simulation.seeds. A scenario on other seeds than the experiment's grades every
          row on those, unless it sets results.claim_seeds itself. The default
          experiment (config/config.yaml) grades fig7-backward-beats-forward on the
          short corridor on 400 seeds (README, "Whether a verdict depends on the seeds").
        propertyNames: {pattern: "^[a-z0-9][a-z0-9-]*$"}
        additionalProperties:
          oneOf:
            - {type: integer, minimum: 2, maximum: 1000}
            - type: object
              minProperties: 1
              propertyNames: {pattern: "^[a-z][a-z0-9_]*$"}
              additionalProperties: {type: integer, minimum: 2, maximum: 1000}
      bootstrap: {type: integer, minimum: 100, default: 10000}
      fig6:
        type: object
        additionalProperties: false
        default: {}
        properties:
          graph: {type: string, enum: [short, long], default: short}
          strategy: {type: string, pattern: "^[a-z][a-z0-9_]*$", default: rnd_learn}
          motivation: {type: string, pattern: "^[a-z][a-z0-9_]*$", default: progress}
          frames: {type: [integer, "null"], minimum: 1, default: null}
          test:
            type: string
            enum: [friedman, kruskal]
            default: friedman
            description: >-
              Fig. 6's test of whether rooms differ: friedman (Friedman's test blocked by
              seed, since the rooms' errors of one seed come from the same run; Wilcoxon's
              signed-rank test for two rooms), or kruskal (Kruskal-Wallis, the rooms as
              independent groups).
      stand_in:
        type: object
        default: {}
        description: >-
          strategy -> the strategy whose runs the claims read in its place (every claim arm
          of the key's strategy is read from the value's runs with the same motivation).
        propertyNames: {pattern: "^[a-z][a-z0-9_]*$"}
        additionalProperties: {type: string, pattern: "^[a-z][a-z0-9_]*$"}
  scenarios:
    type: object
    additionalProperties: false
    default: {}
    description: >-
      Named sets of overrides of the stages after perception, each run beside the base
      experiment under results/<experiment>/scenarios/<name>/ (rliac.scenarios).
    properties:
      define:
        type: object
        default: {}
        propertyNames: {pattern: "^[a-z][a-z0-9_]*$"}
        additionalProperties:
          type: object
          additionalProperties: false
          properties:
            description: {type: string}
            reruns: {type: string, enum: [auto, all]}
            simulation_seed: {type: integer, minimum: 0}
            simulation: {type: object}
            learner: {type: object}
            progress: {type: object}
            planner: {type: object}
            results: {type: object}
      run:
        oneOf:
          - {type: string, enum: [all]}
          - type: array
            items: {type: string, pattern: "^[a-z][a-z0-9_]*$"}
            uniqueItems: true
        default: []
      seeds:
        type: [integer, "null"]
        minimum: 1
        maximum: 1000
        default: null
        description: >-
          The seeds of every scenario that does not set simulation.seeds itself, at most the
          experiment's (null: the experiment's). When fewer, the ablation compares the
          scenarios with the base experiment graded on the same first seeds.
