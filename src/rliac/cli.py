"""The ``rliac`` command: one subcommand per workflow rule, so any step runs on its own.

    rliac config check config/ci.yaml
    rliac synthesize --config config/ci.yaml --sequence room1_1
    rliac download --url URL --sha256 HEX --out resources/rgbd-scenes-v1
    rliac dataset index results/ci/data/rgbd-scenes
    rliac dataset check results/ci/data/rgbd-scenes
    rliac prepare --config config/ci.yaml
    rliac odometry --dataset-root DIR --sequence desk_1 --out desk_1.tum
    rliac segment --dataset-root DIR --sequence desk_1 --out desk_1_masks.npz
    rliac features --dataset-root DIR --sequence desk_1 --out desk_1_features.npz
    rliac groundtruth --dataset-root DIR --sequence desk_1 --out desk_1_truth.npz
    rliac regions --ground desk_1_ground.tsv --sequence desk_1 --out-dir DIR
    rliac cache build ... / rliac cache show FILE
    rliac learnability --regions-dir DIR --samples-dir DIR --config config/ci.yaml --out-dir DIR
    rliac qc warnings --manifest results/ci/data/dataset.json --graph GRAPH.json... --out-dir DIR
    rliac results claims --runs results/ci/runs --config config/ci.yaml --out DIR
    rliac results ablation --runs results/default/runs --config config/ablation.yaml --out DIR
    rliac results blocks --runs results/default/runs --claim fig7-rliac-fastest --out DIR
    rliac regression check results/ci/tables/summary.tsv

Errors caused by the input (a missing file, a corrupt image, a bad configuration key)
and errors of the file system (read-only, full, a name too long) print one line naming
the file or key and exit with status 2.
"""

from __future__ import annotations

import argparse
import json
import logging
import sys
from collections.abc import Sequence
from pathlib import Path

from rliac import __version__
from rliac.errors import ConfigError, DataError, RliacError, os_error_message

log = logging.getLogger("rliac.cli")


def _cmd_config_experiment(args: argparse.Namespace) -> int:
    """The experiment a Snakemake command line runs: config/config.yaml, then every
    ``--configfile`` on top, then ``--config experiment=...``, as Snakemake merges them."""
    from rliac.config import merge_files

    p = argparse.ArgumentParser(add_help=False)
    p.add_argument("--configfile", "--configfiles", nargs="+", action="extend", default=[])
    p.add_argument("--config", "-C", nargs="+", action="extend", default=[])
    rest = list(args.snakemake_args)
    if rest[:1] == ["--"]:
        rest = rest[1:]
    known, _ = p.parse_known_args(rest)
    name = merge_files(known.configfile).get("experiment")
    for item in known.config:
        key, _, value = item.partition("=")
        if key == "experiment":
            name = value
    if not name:
        raise ConfigError("no 'experiment' key in config/config.yaml or the --configfile(s)")
    print(name)
    return 0


def _cmd_config_check(args: argparse.Namespace) -> int:
    """Validate FILE... merged onto config/config.yaml as Snakemake merges its
    ``--configfile`` (:func:`rliac.config.load_config`), and show the result."""
    import yaml

    from rliac.config import load_config, plain

    config = load_config(args.file)
    print(f"{', '.join(map(str, args.file))}: valid")
    if args.show:
        print(yaml.safe_dump(plain(config), sort_keys=False), end="")
    return 0


def _cmd_synthesize(args: argparse.Namespace) -> int:
    import rliac.config
    import rliac.layout as layout
    from rliac.data.synthetic import SyntheticSpec, render_sequence, sequence_names

    config = rliac.config.load_config(args.config)
    if config["dataset"]["source"] != "synthetic":
        raise RliacError(f"{args.config}: dataset.source is not 'synthetic'")
    spec = SyntheticSpec.from_config(config["synthetic"])
    root = Path(args.dataset_root or layout.synthetic_dataset_root(config))
    gt_root = Path(args.groundtruth_root or layout.synthetic_groundtruth_root(config))
    names = sequence_names(spec)
    if args.sequence:
        known = {seq: scene for scene, seq in names}
        unknown = [s for s in args.sequence if s not in known]
        if unknown:
            raise RliacError(
                f"unknown sequence(s) {', '.join(unknown)}; this building has {', '.join(known)}"
            )
        names = [(known[s], s) for s in args.sequence]
    for scene, seq in names:
        render_sequence(spec, scene, seq, root, gt_root, logger=log)
        print(f"{root / scene / seq}")
    return 0


def _cmd_download(args: argparse.Namespace) -> int:
    from rliac.data.download import Archive, fetch_dataset

    sums = args.sha256 or []
    if sums and len(sums) != len(args.url):
        raise RliacError("give one --sha256 per --url (or none)")
    archives = [Archive(u, sums[i] if sums else None) for i, u in enumerate(args.url)]
    root = fetch_dataset(
        archives, Path(args.out), Path(args.cache_dir), timeout_s=args.timeout, logger=log
    )
    print(root)
    return 0


def _cmd_dataset_index(args: argparse.Namespace) -> int:
    from rliac.formats.frames import index_dataset

    index = index_dataset(args.root)
    rows = [
        {
            "scene": s.scene,
            "sequence": s.name,
            "frames": len(s),
            "labels": str(s.labels_path) if s.labels_path else None,
        }
        for s in index.values()
    ]
    if args.json:
        print(json.dumps(rows, indent=2))
    else:
        print(f"{'sequence':<24} {'scene':<18} {'frames':>6}  labels")
        for r in rows:
            print(f"{r['sequence']:<24} {r['scene']:<18} {r['frames']:>6}  {r['labels'] or '-'}")
    return 0


def _cmd_dataset_check(args: argparse.Namespace) -> int:
    from rliac.formats.frames import index_dataset, read_frame
    from rliac.progressbar import Progress

    index = index_dataset(args.root)
    names = args.sequence or list(index)
    for name in names:
        if name not in index:
            raise RliacError(f"sequence '{name}' is not in {args.root}")
    total = sum(len(index[n]) for n in names)
    with Progress(total, "check", logger=log) as progress:
        for name in names:
            seq = index[name]
            boxes = seq.boxes()
            for frame in seq.frames:
                read_frame(frame)
                progress.update()
            n_boxes = sum(len(b) for b in boxes)
            print(f"{name}: {len(seq)} frames, {n_boxes} boxes: ok")
    return 0


def _cmd_prepare(args: argparse.Namespace) -> int:
    import rliac.config
    import rliac.layout as layout
    from rliac.data.download import locate_dataset_root
    from rliac.data.prepare import build_manifest
    from rliac.formats.manifest import write_manifest

    config = rliac.config.load_config(args.config)
    if config["dataset"]["source"] == "synthetic":
        root = layout.synthetic_dataset_root(config)
        gt_root: Path | None = layout.synthetic_groundtruth_root(config)
    else:
        root = locate_dataset_root(layout.real_dataset_search_root(config))
        gt_root = None
    manifest = build_manifest(
        config["dataset"]["source"],
        root,
        gt_root,
        rliac.config.intrinsics(config),
        rliac.config.sequences(config),
        check_all_frames=args.all_frames,
        groundtruth_source=config["groundtruth"]["source"],
    )
    out = Path(args.out or layout.manifest_path(config))
    write_manifest(out, manifest)
    print(out)
    return 0


def _section(args: argparse.Namespace, name: str) -> dict:
    """The ``name`` section of ``--config`` (validated, with defaults), or {}."""
    if getattr(args, "config", None) is None:
        return {}
    return _load(args.config)[name]


def _intrinsics(args: argparse.Namespace, dataset_root: Path, sequence: str):
    """Intrinsics from --fx/--fy/--cx/--cy, or the dataset's scaled to the frames' size."""
    from rliac.formats.frames import Intrinsics, read_rgb
    from rliac.perception.jobs import open_sequence

    seq = open_sequence(dataset_root, sequence)
    h, w = read_rgb(seq.frames[0].rgb_path).shape[:2]
    given = [args.fx, args.fy, args.cx, args.cy]
    if all(v is None for v in given):
        return Intrinsics.rgbd_scenes().scaled(w, h)
    if any(v is None for v in given):
        raise RliacError("give all of --fx --fy --cx --cy, or none")
    return Intrinsics(args.fx, args.fy, args.cx, args.cy, width=w, height=h)


def _cmd_odometry(args: argparse.Namespace) -> int:
    from rliac.perception.jobs import odometry_job
    from rliac.perception.odometry import OdometryParams

    params = OdometryParams.from_config(_section(args, "odometry"))
    k = _intrinsics(args, args.dataset_root, args.sequence)
    ground = args.ground or args.out.with_name(args.out.stem + "_ground.tsv")
    odometry_job(
        args.dataset_root, args.sequence, k, params, args.out, ground, fps=args.fps, logger=log
    )
    print(args.out)
    print(ground)
    return 0


def _cmd_segment(args: argparse.Namespace) -> int:
    from rliac.perception.features import FeatureParams
    from rliac.perception.jobs import segmentation_job
    from rliac.perception.segmentation import SegmentationParams

    segmentation_job(
        args.dataset_root,
        args.sequence,
        _intrinsics(args, args.dataset_root, args.sequence),
        SegmentationParams.from_config(_section(args, "segmentation")),
        FeatureParams.from_config(_section(args, "features")),
        args.out,
        seed=args.seed,
        logger=log,
    )
    print(args.out)
    return 0


def _cmd_features(args: argparse.Namespace) -> int:
    from rliac.perception.features import FeatureParams
    from rliac.perception.jobs import features_job

    features_job(
        args.dataset_root,
        args.sequence,
        FeatureParams.from_config(_section(args, "features")),
        args.out,
        logger=log,
    )
    print(args.out)
    return 0


def _cmd_groundtruth(args: argparse.Namespace) -> int:
    from rliac.perception.features import FeatureParams
    from rliac.perception.jobs import groundtruth_job
    from rliac.perception.segmentation import SegmentationParams

    groundtruth_job(
        args.dataset_root,
        args.groundtruth_root,
        args.sequence,
        _intrinsics(args, args.dataset_root, args.sequence),
        SegmentationParams.from_config(_section(args, "segmentation")),
        FeatureParams.from_config(_section(args, "features")),
        args.out,
        seed=args.seed,
        logger=log,
    )
    print(args.out)
    return 0


def _cmd_regions(args: argparse.Namespace) -> int:
    from rliac.formats.ground_poses import read_ground_poses
    from rliac.perception.jobs import regions_job
    from rliac.perception.regions import RegionParams

    poses = read_ground_poses(args.ground)
    out = Path(args.out_dir)
    frames_p = out / f"{args.sequence}_regions.tsv"
    cent_p = out / f"{args.sequence}_centroids.tsv"
    regions_job(
        args.sequence,
        args.role,
        (poses.frame, poses.xy_theta),
        RegionParams.from_config(_section(args, "regions")),
        frames_p,
        cent_p,
        logger=log,
    )
    print(frames_p)
    print(cent_p)
    return 0


def _cmd_cache_build(args: argparse.Namespace) -> int:
    from rliac.perception.jobs import cache_job

    cache_job(
        args.dataset_root,
        args.sequence,
        args.role,
        _intrinsics(args, args.dataset_root, args.sequence),
        args.trajectory,
        args.segmentation,
        args.groundtruth,
        args.features,
        args.out,
        logger=log,
    )
    print(args.out)
    return 0


def _cmd_cache_show(args: argparse.Namespace) -> int:
    from rliac.formats.cache import read_cache

    c = read_cache(args.file, fields=["segmentation"])
    meta = c.meta
    print(
        f"{args.file}: {meta.get('cache_format')} cache of {meta.get('sequence')} "
        f"({meta.get('role')}), {len(c.index)} frames"
    )
    print(
        f"  image {meta.get('image_size')}, features {meta.get('feature_size')} x "
        f"{meta.get('feature_channels')}"
    )
    print(
        f"  ground truth: {int(c.has_groundtruth.sum())} frames ({meta.get('groundtruth_source')})"
    )
    return 0


def _cmd_samples(args: argparse.Namespace) -> int:
    from rliac.explore.jobs import samples_job

    grid = args.grid
    if grid is None:
        from rliac.config import section_values

        grid = section_values("simulation", {})["grid"]
    samples_job(args.cache, grid, args.out, logger=log)
    print(args.out)
    return 0


def _region_table_paths(regions_dir: Path) -> tuple[list[Path], list[Path]]:
    frames = sorted(Path(regions_dir).glob("*_regions.tsv"))
    if not frames:
        raise RliacError(f"no <sequence>_regions.tsv in {regions_dir}")
    cents = [p.with_name(p.name[: -len("_regions.tsv")] + "_centroids.tsv") for p in frames]
    return frames, cents


def _cmd_graph_build(args: argparse.Namespace) -> int:
    from rliac.explore.jobs import graph_job

    config = _load(args.config)
    rooms = [s for _, s, role in _sequences(config) if role == "room"]
    corridors = [s for _, s, role in _sequences(config) if role == "corridor"]
    frames, cents = _region_table_paths(args.regions_dir)
    out = Path(args.out)
    graph_job(
        args.variant,
        config["building"],
        rooms,
        corridors,
        frames,
        cents,
        out,
        out.with_name(out.stem + "_region_map.dat"),
        out.with_name(out.stem + ".png"),
        learn_time_s=config["simulation"]["learn_time_s"],
        logger=log,
    )
    print(out)
    return 0


def _cmd_graph_import(args: argparse.Namespace) -> int:
    from rliac.formats.graph import import_region_map, write_graph

    graph = import_region_map(args.file)
    graph.validate(require_frames=False)
    write_graph(args.out, graph)
    print(args.out)
    return 0


def _cmd_graph_export(args: argparse.Namespace) -> int:
    from rliac.formats.graph import export_region_map, read_graph

    export_region_map(read_graph(args.graph, require_frames=False), args.out)
    print(args.out)
    return 0


def _cmd_simulate(args: argparse.Namespace) -> int:
    from rliac.config import run_seed
    from rliac.explore.jobs import simulate_job

    config = _load(args.config)
    frames, cents = _region_table_paths(args.regions_dir)
    samples = [Path(args.samples_dir) / (p.name[: -len("_regions.tsv")] + ".npz") for p in frames]
    out = Path(args.out)
    simulate_job(
        args.graph,
        frames,
        cents,
        samples,
        args.strategy,
        args.motivation,
        run_seed(config, args.seed),
        config["simulation"],
        out,
        out.with_suffix(".mcap"),
        learner=config["learner"],
        progress=config["progress"],
        planner=config["planner"],
        logger=log,
    )
    print(out)
    return 0


def _cmd_learnability(args: argparse.Namespace) -> int:
    from rliac.explore.learnability import learnability_job

    config = _load(args.config)
    rooms = args.sequence or [s for _, s, role in _sequences(config) if role == "room"]
    regions, samples = Path(args.regions_dir), Path(args.samples_dir)
    out = Path(args.out_dir)
    learnability_job(
        rooms,
        [samples / f"{r}.npz" for r in rooms],
        [regions / f"{r}_regions.tsv" for r in rooms],
        [regions / f"{r}_centroids.tsv" for r in rooms],
        config["learner"],
        config["seed"],
        args.seeds or config["simulation"]["seeds"],
        out / "learnability.tsv",
        out / "learnability_curves.tsv",
        out / "learnability.png",
        logger=log,
    )
    print(out / "learnability.tsv")
    return 0


def _cmd_qc_warnings(args: argparse.Namespace) -> int:
    from rliac.qc import qc_warnings_job

    out = Path(args.out_dir)
    table, page = out / "warnings.tsv", out / "warnings.html"
    qc_warnings_job(args.manifest, list(args.graph), table, page, logger=log)
    print(table)
    print(page)
    return 0


def _run_tables(runs_dir: Path) -> list[Path]:
    paths = sorted(runs_dir.glob("*/*/*/seed*.tsv"))
    if not paths:
        raise DataError(
            f"no run tables under {runs_dir} (expected <graph>/<strategy>/<motivation>/seed<k>.tsv)"
        )
    return paths


def _claim_graphs(args, paths: list[Path]) -> list[Path]:
    """The navigation graphs of the runs' graphs (``--graphs``, default the runs
    folder's sibling ``graphs/``): the novelty claim reads their corridor share."""
    graphs_dir = args.graphs if args.graphs is not None else args.runs.parent / "graphs"
    graphs = [graphs_dir / f"{g}.json" for g in sorted({p.parts[-4] for p in paths})]
    found = [g for g in graphs if g.is_file()]
    if args.graphs is not None and len(found) < len(graphs):
        missing = ", ".join(str(g) for g in graphs if not g.is_file())
        raise DataError(f"--graphs: no navigation graph {missing}")
    if len(found) < len(graphs):
        log.warning(
            "no navigation graph for every graph of the runs under %s: the novelty "
            "claim is not tested there (give --graphs DIR)",
            graphs_dir,
        )
    return found


def _cmd_results(args) -> int:
    from rliac.analysis import jobs

    config = _load(args.config)
    paths = _run_tables(args.runs)
    out = args.out
    sim, res = config["simulation"], config["results"]
    if args.what == "summary":
        jobs.summary_job(paths, sim, res, out / "summary.tsv", out / "summary.html", logger=log)
    elif args.what == "ablation":
        _results_ablation(args, config)
    elif args.what == "blocks":
        if args.block < 1:
            raise ConfigError(f"--block: seeds per block must be >= 1, got {args.block}")
        jobs.seed_blocks_job(
            paths,
            sim,
            res,
            config["seed"],
            args.block,
            out / "claims_by_seed_block.tsv",
            ids=args.claim or None,
            graph_paths=_claim_graphs(args, paths),
            logger=log,
        )
    elif args.what == "claims":
        found = _claim_graphs(args, paths)
        jobs.claims_job(
            paths,
            sim,
            res,
            config["seed"],
            out / "claims.tsv",
            out / "claims.html",
            out / "claims_verdicts.rst",
            graph_paths=found,
            logger=log,
        )
    else:
        from rliac.layout import FIGURE_STEMS

        stem = out / FIGURE_STEMS[args.what]
        jobs.figure_job(
            args.what,
            paths,
            sim,
            res,
            [stem.with_suffix(".png"), stem.with_suffix(".pdf")],
            logger=log,
        )
    print(out)
    return 0


def _results_ablation(args, config: dict) -> None:
    """The claims of the base sweep and of every scenario of ``scenarios.run`` (its own
    runs under ``--scenarios``, the others the base sweep's), and the ablation table,
    sentences and figure: the rules scenario_claims and ablation outside Snakemake."""
    from rliac import scenarios as sc
    from rliac.analysis.ablation import ablation_job
    from rliac.analysis.jobs import claims_job

    source = str(args.config) if args.config else "config"
    chosen = sc.scenarios_to_run(config, source)
    if not chosen:
        raise ConfigError(
            f"{source}: no scenario in scenarios.run, nothing to compare (give --config "
            "with scenarios, e.g. config/ablation.yaml)"
        )
    root = str(args.runs.parent)
    scen_dir = str(args.scenarios) if args.scenarios is not None else None
    graphs_dir = args.graphs if args.graphs is not None else args.runs.parent / "graphs"
    graphs = [graphs_dir / f"{g}.json" for g in config["simulation"]["graphs"]]
    missing = [str(g) for g in graphs if not g.is_file()]
    if missing:
        raise DataError(f"no navigation graph {', '.join(missing)} (give --graphs DIR)")
    out = args.out
    tables = {sc.BASE: out / "claims.tsv"}
    runs = {sc.BASE: sc.base_runs(config, root)}
    results = {sc.BASE: (config["simulation"], config["results"])}
    base = sc.base_at_seeds(config)
    if base is not None:  # compared on the scenarios' (fewer) seeds
        tables[sc.BASE] = out / "scenarios" / sc.BASE / "claims.tsv"
        runs[sc.BASE] = [path for path, _ in sc.scenario_runs(base, root, scen_dir)]
        results[sc.BASE] = (base.config["simulation"], base.config["results"])
    for s in chosen:
        tables[s.name] = out / "scenarios" / s.name / "claims.tsv"
        runs[s.name] = [path for path, _ in sc.scenario_runs(s, root, scen_dir)]
        results[s.name] = (s.config["simulation"], s.config["results"])
    for name, path in tables.items():
        sim, res = results[name]
        claims_job(
            runs[name],
            sim,
            res,
            config["seed"],
            path,
            path.with_suffix(".html"),
            path.with_name("claims_verdicts.rst"),
            graph_paths=graphs,
            logger=log,
        )
    ablation_job(
        tables,
        {s.name: s.changes() for s in chosen},
        out / "ablation.tsv",
        out / "ablation.html",
        out / "ablation_sentences.rst",
        [out / "ablation.png", out / "ablation.pdf"],
        descriptions={s.name: s.description for s in chosen},
        logger=log,
    )


def _cmd_regression(args) -> int:
    from rliac.analysis import regression
    from rliac.formats.result_tables import read_summary

    if args.action == "refresh":
        expected = regression.expected_from_summary(read_summary(args.summary))
        regression.write_expected(args.expected, expected)
        regression.write_platform(regression.platform_path(args.expected), args.summary)
        print(
            f"{args.expected}: {len(expected)} rows from {args.summary}; this platform in "
            f"{regression.platform_path(args.expected)}"
        )
        return 0
    check = regression.check_files(args.summary, args.expected, args.mode)
    print(f"{check.mode} check ({check.why})")
    for line in check.problems:
        print(line)
    if check.problems:
        print(f"{len(check.problems)} difference(s) from {check.expected}", file=sys.stderr)
        return 1
    print(f"{args.summary} matches {check.expected}")
    return 0


def _load(path: Path | None) -> dict:
    """The configuration of ``--config FILE`` merged onto config/config.yaml, as
    ``snakemake --configfile FILE`` runs it; without FILE, config/config.yaml's."""
    from rliac.config import load_config

    return load_config([path] if path else [])


def _sequences(config: dict) -> list:
    from rliac.config import sequences

    return sequences(config)


def _add_sequence_args(p: argparse.ArgumentParser, *, camera: bool = True) -> None:
    p.add_argument(
        "--dataset-root", required=True, type=Path, help="a folder in the RGB-D Scenes v1 layout"
    )
    p.add_argument("--sequence", required=True, help="e.g. desk_1")
    p.add_argument("--out", required=True, type=Path)
    p.add_argument(
        "--config", type=Path, help="take the stage's parameters from this configuration file"
    )
    if camera:
        for name in ("fx", "fy", "cx", "cy"):
            p.add_argument(
                f"--{name}",
                type=float,
                help="intrinsics in pixels (default: the dataset's, scaled)",
            )


def _add_config_commands(sub: argparse._SubParsersAction) -> None:
    """``config check``, ``config experiment``: the configuration."""
    cfg = sub.add_parser("config", help="check a configuration file")
    cfg_sub = cfg.add_subparsers(dest="config_command", required=True, metavar="ACTION")
    chk = cfg_sub.add_parser("check", help="validate against the schema, fill defaults")
    chk.add_argument(
        "file",
        type=Path,
        nargs="+",
        help="configuration file(s), merged onto config/config.yaml in order, as "
        "snakemake --configfile FILE... does",
    )
    chk.add_argument("--show", action="store_true", help="print the config with defaults")
    chk.set_defaults(func=_cmd_config_check)
    exp = cfg_sub.add_parser(
        "experiment",
        help="the experiment a Snakemake command line runs: rliac config experiment -- ARGS",
    )
    exp.add_argument("snakemake_args", nargs=argparse.REMAINDER)
    exp.set_defaults(func=_cmd_config_experiment)


def _add_data_commands(sub: argparse._SubParsersAction) -> None:
    """``synthesize``, ``download``, ``dataset``, ``prepare``: the data stage."""
    syn = sub.add_parser(
        "synthesize", help="render the synthetic building (rule synthesize_sequence)"
    )
    syn.add_argument("--config", required=True, type=Path)
    syn.add_argument("--sequence", action="append", help="only this sequence (repeatable)")
    syn.add_argument(
        "--dataset-root", type=Path, help="default: results/<experiment>/data/rgbd-scenes"
    )
    syn.add_argument(
        "--groundtruth-root", type=Path, help="default: results/<experiment>/data/groundtruth"
    )
    syn.set_defaults(func=_cmd_synthesize)

    dl = sub.add_parser(
        "download", help="download and extract RGB-D Scenes v1 (rule download_rgbd_scenes)"
    )
    dl.add_argument("--url", action="append", required=True, help="archive URL (repeatable)")
    dl.add_argument("--sha256", action="append", help="expected checksum, one per --url")
    dl.add_argument("--out", required=True, type=Path, help="folder to extract into")
    dl.add_argument("--cache-dir", default=Path("resources/downloads"), type=Path)
    dl.add_argument("--timeout", default=120.0, type=float, help="seconds")
    dl.set_defaults(func=_cmd_download)

    ds = sub.add_parser("dataset", help="inspect a folder in the RGB-D Scenes v1 layout")
    ds_sub = ds.add_subparsers(dest="dataset_command", required=True, metavar="ACTION")
    idx = ds_sub.add_parser("index", help="list sequences and frame counts")
    idx.add_argument("root", type=Path)
    idx.add_argument("--json", action="store_true")
    idx.set_defaults(func=_cmd_dataset_index)
    dchk = ds_sub.add_parser("check", help="read every frame and label file")
    dchk.add_argument("root", type=Path)
    dchk.add_argument("--sequence", action="append")
    dchk.set_defaults(func=_cmd_dataset_check)

    prep = sub.add_parser(
        "prepare", help="check the sequences, write the manifest (rule dataset_manifest)"
    )
    prep.add_argument("--config", required=True, type=Path)
    prep.add_argument("--out", type=Path, help="default: results/<experiment>/data/dataset.json")
    prep.add_argument(
        "--all-frames", action="store_true", help="read every frame, not only the first"
    )
    prep.set_defaults(func=_cmd_prepare)


def _add_perception_commands(sub: argparse._SubParsersAction) -> None:
    """``odometry``, ``segment``, ``features``, ``groundtruth``, ``regions``,
    ``cache``: the perception stage, one sequence at a time."""
    odo = sub.add_parser("odometry", help="camera trajectory of a sequence (rule odometry)")
    _add_sequence_args(odo)
    odo.add_argument("--ground", type=Path, help="ground-plane poses (default: <out>_ground.tsv)")
    odo.add_argument("--fps", type=float, help="frame rate for the timestamps")
    odo.set_defaults(func=_cmd_odometry)

    seg = sub.add_parser("segment", help="three-state depth segmentation (rule segmentation)")
    _add_sequence_args(seg)
    seg.add_argument("--seed", type=int, default=0)
    seg.set_defaults(func=_cmd_segment)

    feat = sub.add_parser("features", help="the 39 colour features (rule features)")
    _add_sequence_args(feat, camera=False)
    feat.set_defaults(func=_cmd_features)

    gt = sub.add_parser("groundtruth", help="evaluation masks (rule groundtruth)")
    _add_sequence_args(gt)
    gt.add_argument(
        "--groundtruth-root",
        type=Path,
        help="exact masks of a synthetic building (else: boxes and depth)",
    )
    gt.add_argument("--seed", type=int, default=0)
    gt.set_defaults(func=_cmd_groundtruth)

    reg = sub.add_parser("regions", help="regions from ground-plane poses (rule regions)")
    reg.add_argument("--ground", required=True, type=Path, help="<sequence>_ground.tsv")
    reg.add_argument("--sequence", required=True)
    reg.add_argument("--role", choices=["room", "corridor"], default="room")
    reg.add_argument("--out-dir", required=True, type=Path)
    reg.add_argument("--config", type=Path)
    reg.set_defaults(func=_cmd_regions)

    cache = sub.add_parser("cache", help="per-sequence caches (rule cache)")
    cache_sub = cache.add_subparsers(dest="cache_command", required=True, metavar="ACTION")
    cb = cache_sub.add_parser("build", help="gather frames, poses, masks and features")
    _add_sequence_args(cb)
    cb.add_argument("--role", choices=["room", "corridor"], default="room")
    cb.add_argument("--trajectory", required=True, type=Path)
    cb.add_argument("--segmentation", required=True, type=Path)
    cb.add_argument("--groundtruth", required=True, type=Path)
    cb.add_argument("--features", required=True, type=Path)
    cb.set_defaults(func=_cmd_cache_build)
    cs = cache_sub.add_parser("show", help="summarise a cache file")
    cs.add_argument("file", type=Path)
    cs.set_defaults(func=_cmd_cache_show)


def _add_explore_commands(sub: argparse._SubParsersAction) -> None:
    """``samples``, ``graph``, ``simulate``, ``learnability``: learning and
    exploration."""
    smp = sub.add_parser("samples", help="learning samples on the R x R grid (rule samples)")
    smp.add_argument("--cache", required=True, type=Path)
    smp.add_argument(
        "--grid", type=int, default=None, help="R (default: the schema's simulation.grid)"
    )
    smp.add_argument("--out", required=True, type=Path)
    smp.set_defaults(func=_cmd_samples)

    gr = sub.add_parser("graph", help="navigation graphs (rule navigation_graph)")
    gr_sub = gr.add_subparsers(dest="graph_command", required=True, metavar="ACTION")
    gb = gr_sub.add_parser("build", help="build a graph from region tables")
    gb.add_argument(
        "--regions-dir",
        required=True,
        type=Path,
        help="folder of <sequence>_regions.tsv and _centroids.tsv",
    )
    gb.add_argument("--variant", choices=["short", "long"], default="short")
    gb.add_argument("--config", type=Path, help="building and sequences (default: synthetic)")
    gb.add_argument("--out", required=True, type=Path, help="GRAPH.json")
    gb.set_defaults(func=_cmd_graph_build)
    gi = gr_sub.add_parser("import-region-map", help="the authors' region_map.dat -> JSON")
    gi.add_argument("file", type=Path)
    gi.add_argument("--out", required=True, type=Path)
    gi.set_defaults(func=_cmd_graph_import)
    ge = gr_sub.add_parser("export-region-map", help="JSON -> the authors' region_map.dat")
    ge.add_argument("graph", type=Path)
    ge.add_argument("--out", required=True, type=Path)
    ge.set_defaults(func=_cmd_graph_export)

    sm = sub.add_parser("simulate", help="one exploration run (rule simulate)")
    sm.add_argument("--graph", required=True, type=Path)
    sm.add_argument("--regions-dir", required=True, type=Path)
    sm.add_argument("--samples-dir", required=True, type=Path)
    sm.add_argument("--strategy", required=True)
    sm.add_argument("--motivation", default="progress")
    sm.add_argument(
        "--seed",
        type=int,
        default=0,
        help="the run's number k (seed<k>.tsv); its seed is derived from simulation_seed "
        "as the workflow derives it",
    )
    sm.add_argument("--config", type=Path, help="simulation, learner, progress, planner keys")
    sm.add_argument("--out", required=True, type=Path, help="run table (.tsv); log beside it")
    sm.set_defaults(func=_cmd_simulate)

    lb = sub.add_parser(
        "learnability", help="teacher, ceiling and learning curve per room (rule learnability)"
    )
    lb.add_argument("--regions-dir", required=True, type=Path, help="<room>_regions.tsv files")
    lb.add_argument("--samples-dir", required=True, type=Path, help="<room>.npz sample files")
    lb.add_argument(
        "--sequence", action="append", help="a room (repeat; default: the config's rooms)"
    )
    lb.add_argument("--seeds", type=int, help="random frame orders (default: simulation.seeds)")
    lb.add_argument("--config", type=Path, help="seed, learner, simulation and dataset keys")
    lb.add_argument("--out-dir", required=True, type=Path, help="the tables and the figure")
    lb.set_defaults(func=_cmd_learnability)


def _add_qc_commands(sub: argparse._SubParsersAction) -> None:
    """``qc warnings``: quality control over the stages."""
    qc = sub.add_parser("qc", help="quality control over the stages (rule qc_warnings)")
    qc_sub = qc.add_subparsers(dest="qc_command", required=True, metavar="ACTION")
    qw = qc_sub.add_parser(
        "warnings", help="count the warnings of the dataset and of the navigation graphs"
    )
    qw.add_argument(
        "--manifest", required=True, type=Path, help="results/<experiment>/data/dataset.json"
    )
    qw.add_argument(
        "--graph",
        required=True,
        type=Path,
        nargs="+",
        action="extend",
        help="navigation graph(s) <graph>.json, in the order of simulation.graphs",
    )
    qw.add_argument(
        "--out-dir", required=True, type=Path, help="warnings.tsv and warnings.html go here"
    )
    qw.set_defaults(func=_cmd_qc_warnings)


def _add_results_commands(sub: argparse._SubParsersAction) -> None:
    """``results``, ``regression``: the figures, tables and CI regression values."""
    rs = sub.add_parser("results", help="summary, claims or one figure from a folder of run tables")
    rs.add_argument(
        "what",
        choices=["summary", "claims", "blocks", "fig6", "fig7", "fig8", "fig9", "ablation"],
        help="blocks: the claims graded on consecutive blocks of --block seeds and on all "
        "of them (claims_by_seed_block.tsv): whether the seeds resolve each verdict",
    )
    rs.add_argument("--runs", required=True, type=Path, help="results/<experiment>/runs")
    rs.add_argument("--config", type=Path, help="the experiment's configuration file")
    rs.add_argument("--out", required=True, type=Path, help="output folder")
    rs.add_argument(
        "--graphs",
        type=Path,
        help="claims: folder of the navigation graphs <graph>.json (default: the runs "
        "folder's sibling graphs/, if there)",
    )
    rs.add_argument(
        "--scenarios",
        type=Path,
        help="ablation: folder of the scenarios' outputs, <name>/runs/... (default: the "
        "runs folder's sibling scenarios/); the scenarios are those of scenarios.run",
    )
    rs.add_argument(
        "--block",
        type=int,
        default=20,
        help="blocks: seeds per block (default 20, the default experiment's number)",
    )
    rs.add_argument(
        "--claim",
        action="append",
        metavar="ID",
        help="blocks: only this claim's rows (repeatable; default every claim; the "
        "correction for the number of rows is over every claim all the same)",
    )
    rs.set_defaults(func=_cmd_results)

    rg = sub.add_parser(
        "regression", help="the CI regression values: refresh them, or check a summary"
    )
    rg.add_argument("action", choices=["refresh", "check"])
    rg.add_argument("summary", type=Path, help="a summary.tsv (results/ci/tables/summary.tsv)")
    rg.add_argument(
        "--expected",
        type=Path,
        default=Path("tests/regression/ci_summary.tsv"),
        help="the expected values (default: %(default)s); their platform is in "
        "<stem>.platform.json beside them",
    )
    rg.add_argument(
        "--mode",
        choices=["auto", "exact", "tolerance"],
        default="auto",
        help="check: exact values, within the tolerances, or (auto, the default) exact on "
        "the platform the values were made on and within the tolerances elsewhere",
    )
    rg.set_defaults(func=_cmd_regression)


def build_parser() -> argparse.ArgumentParser:
    """The ``rliac`` command line: one subcommand per workflow rule."""
    p = argparse.ArgumentParser(prog="rliac", description=__doc__.split("\n\n")[0])
    p.add_argument("--version", action="version", version=f"rliac {__version__}")
    p.add_argument("-v", "--verbose", action="store_true", help="log debug messages")
    sub = p.add_subparsers(dest="command", required=True, metavar="COMMAND")
    _add_config_commands(sub)
    _add_data_commands(sub)
    _add_perception_commands(sub)
    _add_explore_commands(sub)
    _add_qc_commands(sub)
    _add_results_commands(sub)
    return p


def main(argv: Sequence[str] | None = None) -> int:
    from rliac.logs import configure

    args = build_parser().parse_args(argv)
    configure(None, logging.DEBUG if args.verbose else logging.INFO)
    try:
        return int(args.func(args) or 0)
    except RliacError as exc:
        print(f"rliac: error: {exc}", file=sys.stderr)
        return 2
    except OSError as exc:  # the file system: read-only, full, a name too long, ...
        print(f"rliac: error: {os_error_message(exc)}", file=sys.stderr)
        return 2


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
