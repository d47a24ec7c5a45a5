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
    description: Name of the experiment; every output goes under results/<experiment>/.
  seed:
    type: integer
    minimum: 0
    default: 0
    description: Master seed. Every random choice of every job derives from it.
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
        minimum: 0.5
        maximum: 10
        default: 4.0
      fps:
        type: number
        exclusiveMinimum: 0
        default: 5.0
