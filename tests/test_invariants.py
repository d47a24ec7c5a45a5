"""Each invariant has one definition that every user imports: the mask encoding, the
feature grid and its nearest-neighbour sampling, the action vocabulary and the random
stream of the compiled kernels."""

from __future__ import annotations

import ast
import doctest
from fractions import Fraction
from pathlib import Path

import numba
import numpy as np
import pytest

import rliac.explore._random as random_mod
import rliac.formats.actions as actions
import rliac.formats.grid as grid_mod
from rliac.explore import environment, learner, planner, strategies
from rliac.formats import cache, graph, runs, samples
from rliac.formats.frames import Intrinsics
from rliac.formats.grid import FeatureGrid, grid_shape, nearest_indices
from rliac.perception import evaluation_masks, features, jobs, segmentation

SRC = Path(__file__).resolve().parents[1] / "src" / "rliac"

# name -> the one module (path under src/rliac) that may define it
OWNERS = {
    "SALIENT": "formats/cache.py",
    "NOT_SALIENT": "formats/cache.py",
    "UNKNOWN": "formats/cache.py",
    "MASK_ENCODING": "formats/cache.py",
    "MOVES": "formats/actions.py",
    "ACTIONS": "formats/actions.py",
    "DIRECTIONS": "formats/actions.py",
    "OPPOSITE": "formats/actions.py",
    "STAY": "formats/actions.py",
    "LEARN": "formats/actions.py",
    "N_MOVES": "formats/actions.py",
    "nearest_indices": "formats/grid.py",
    "grid_shape": "formats/grid.py",
    "splitmix64": "explore/_random.py",
}
# names that were copies of an owner's (a definition of any of them is one more copy)
COPIES = {
    "_nearest_index": "nearest_indices",
    "grid_indices": "nearest_indices",
    "_grid_shape": "grid_shape",
    "_splitmix64": "splitmix64",
    "MOVE_NAMES": "MOVES",
    "ACTION_NAMES": "ACTIONS",
}
# the same name for another idea: the image directions of the neighbour features
OTHER_IDEAS = {("perception/features.py", "DIRECTIONS")}


def _definitions(tree: ast.Module) -> list[tuple[str, int]]:
    """Module-level names bound by an assignment or a def: ``[(name, line)]``."""
    out = []
    for node in tree.body:
        if isinstance(node, ast.FunctionDef | ast.AsyncFunctionDef | ast.ClassDef):
            out.append((node.name, node.lineno))
        elif isinstance(node, ast.Assign | ast.AnnAssign):
            targets = node.targets if isinstance(node, ast.Assign) else [node.target]
            for t in targets:
                for n in ast.walk(t):
                    if isinstance(n, ast.Name):
                        out.append((n.id, node.lineno))
    return out


def test_every_invariant_is_defined_once():
    """No module but the owner defines an invariant's name, nor one of its old copies
    (an import, ``from owner import NAME``, is how the others use it)."""
    found = []
    for path in sorted(SRC.rglob("*.py")):
        rel = path.relative_to(SRC).as_posix()
        for name, line in _definitions(ast.parse(path.read_text(encoding="utf-8"))):
            owner = OWNERS.get(COPIES.get(name, name))
            if (rel, name) in OTHER_IDEAS:
                continue
            if owner is not None and (rel != owner or name in COPIES):
                found.append(f"{rel}:{line}: {name} (defined in {owner})")
    assert not found, "invariants defined again:\n" + "\n".join(found)


def test_the_owners_checker_finds_a_copy():
    tree = ast.parse("SALIENT = 255\ndef _splitmix64(s):\n    return s\nx: int = 1\n")
    assert _definitions(tree) == [("SALIENT", 1), ("_splitmix64", 2), ("x", 4)]


# --- mask encoding -----------------------------------------------------------------------


def test_every_user_has_the_owners_mask_values():
    assert (cache.SALIENT, cache.NOT_SALIENT, cache.UNKNOWN) == (255, 0, 128)
    assert cache.MASK_ENCODING == {"salient": 255, "not_salient": 0, "unknown": 128}
    for module in (jobs, evaluation_masks, segmentation, environment):
        assert module.SALIENT is cache.SALIENT and module.UNKNOWN is cache.UNKNOWN
    assert jobs.MASK_ENCODING is cache.MASK_ENCODING


# --- feature grid ------------------------------------------------------------------------


def test_nearest_indices_is_the_pixel_containing_each_centre():
    for n_in in range(1, 70):
        for n_out in range(1, 70):
            want = [int(Fraction(2 * i + 1, 2 * n_out) * n_in) for i in range(n_out)]
            assert nearest_indices(n_in, n_out).tolist() == want, (n_in, n_out)
    assert nearest_indices(640, 320).tolist() == list(range(1, 640, 2))
    assert nearest_indices(5, 0).shape == (0,)
    with pytest.raises(ValueError, match="n_in >= 1"):
        nearest_indices(0, 3)


@pytest.mark.parametrize("shape", [(480, 640), (120, 160), (333, 517), (3, 640), (1, 10000)])
@pytest.mark.parametrize("width", [8, 160, 320])
def test_features_masks_and_grid_agree_on_the_shape(shape, width):
    h, w = shape
    grid = FeatureGrid(width)
    want = max(1, int(Fraction(h * width, w) + Fraction(1, 2))), width  # round half up
    assert grid.shape(h, w) == want == grid_shape(h, w, width)
    assert features.feature_shape(h, w, features.FeatureParams(width=width)) == want
    assert features.FeatureParams(width=width).grid == grid
    assert (
        segmentation.output_shape(h, w, segmentation.SegmentationParams(output_width=width)) == want
    )
    rows, cols = grid.nearest_indices(h, w)
    assert (len(rows), len(cols)) == want
    assert rows.tolist() == nearest_indices(h, want[0]).tolist()


def test_every_resize_samples_the_same_pixels():
    """The feature resize, the evaluation masks and the learning grid read the same
    input pixels as the grid's indices."""
    rng = np.random.default_rng(4)
    image = rng.integers(1, 255, (37, 53), dtype=np.uint8)
    rows, cols = FeatureGrid(20).nearest_indices(37, 53)
    sampled = image[rows[:, None], cols[None, :]]
    np.testing.assert_array_equal(features.resize_nearest(image, sampled.shape), sampled)
    instance = np.where(image > 128, image, 0).astype(np.uint8)
    truth = evaluation_masks.groundtruth_from_instance_mask(instance, sampled.shape)
    np.testing.assert_array_equal(truth == cache.SALIENT, sampled > 128)
    cells = samples.to_grid(image[None], 6)[0]
    np.testing.assert_array_equal(
        cells, image[nearest_indices(37, 6)][:, nearest_indices(53, 6)].ravel()
    )


def test_segmentation_masks_lie_on_the_feature_grid():
    depth = np.full((90, 130), 1500, np.uint16)
    k = Intrinsics.rgbd_scenes().scaled(130, 90)
    params = jobs._segmentation_params(segmentation.SegmentationParams(), FeatureGrid(64))
    mask = segmentation.segment(depth, k, params, seed=0)
    assert mask.shape == FeatureGrid(64).shape(90, 130) == (44, 64)


def test_feature_grid_refuses_bad_sizes():
    with pytest.raises(ValueError, match="grid width"):
        FeatureGrid(0)
    with pytest.raises(ValueError, match="image height"):
        FeatureGrid(10).shape(0, 10)
    with pytest.raises(features.FeatureInputError, match="image width"):
        features.feature_shape(10, -1)
    assert FeatureGrid.from_config({"width": 96, "superpixels": 10}) == FeatureGrid(96)


# --- action vocabulary -------------------------------------------------------------------


def test_every_user_has_the_owners_actions():
    assert actions.ACTIONS == ("up", "down", "left", "right", "stay", "learn")
    assert actions.ACTIONS[: actions.N_MOVES] == actions.MOVES
    assert (actions.N_MOVES, actions.STAY, actions.LEARN) == (5, 4, 5)
    assert graph.MOVES is actions.MOVES and graph.DIRECTIONS is actions.DIRECTIONS
    assert planner.ACTIONS is actions.ACTIONS and planner.N_MOVES == actions.N_MOVES
    for module in (planner, strategies, environment):
        assert (module.LEARN, module.STAY) == (actions.LEARN, actions.STAY)
    assert environment.ACTIONS is actions.ACTIONS
    for d, back in actions.OPPOSITE.items():
        assert actions.OPPOSITE[back] == d and d in actions.DIRECTIONS


def test_run_tables_accept_exactly_the_logged_actions():
    cells = runs.run_table_cells("action")
    assert tuple(cells.choices) == actions.LOGGED_ACTIONS
    assert set(actions.LOGGED_ACTIONS) == {"start", "learn"} | set(actions.MOVES) | {
        f"{m}+learn" for m in actions.MOVES
    }


# --- random stream -----------------------------------------------------------------------


def _splitmix64_reference(state: int) -> tuple[int, int]:
    """SplitMix64 in Python integers (Vigna's splitmix64.c)."""
    mask = (1 << 64) - 1
    state = (state + 0x9E3779B97F4A7C15) & mask
    z = state
    z = ((z ^ (z >> 30)) * 0xBF58476D1CE4E5B9) & mask
    z = ((z ^ (z >> 27)) * 0x94D049BB133111EB) & mask
    return state, z ^ (z >> 31)


@pytest.mark.parametrize("seed", [0, 1, 12345, 2**63 + 7, 2**64 - 1])
def test_splitmix64_is_the_reference_stream(seed):
    state, ref = seed, seed
    for _ in range(5):
        state, z = random_mod.splitmix64(np.uint64(state))
        ref, want = _splitmix64_reference(ref)
        assert (state, z) == (ref, want)


def test_the_kernels_use_the_one_splitmix64():
    assert planner._splitmix64 is random_mod.splitmix64
    assert learner._splitmix64 is random_mod.splitmix64


def _draws_ir(draw) -> str:
    """The optimised code of a small kernel that draws from ``draw`` in a loop, as the
    planner's and the forest's kernels do."""

    @numba.njit
    def kernel(seed, n):
        state = np.uint64(seed)
        acc = np.uint64(0)
        for _ in range(n):
            state, z = draw(state)
            acc ^= z
        return acc

    assert kernel(3, 4) == np.bitwise_xor.reduce(
        [np.uint64(_splitmix64_reference_stream(3, 4)[k]) for k in range(4)]
    )
    return next(iter(kernel.inspect_llvm().values()))


def _splitmix64_reference_stream(seed: int, n: int) -> list[int]:
    out, state = [], seed
    for _ in range(n):
        state, z = _splitmix64_reference(state)
        out.append(z)
    return out


def test_splitmix64_is_inlined_into_the_kernels():
    """numba compiles a draw into the kernel that makes it: the kernel's code refers to
    no splitmix64 function (it does when the draw is an ordinary njit function)."""
    assert "splitmix64" not in _draws_ir(random_mod.splitmix64)
    assert "splitmix64" in _draws_ir(numba.njit(random_mod.splitmix64.py_func))


def test_doctests_of_the_owners():
    for module in (grid_mod, random_mod, actions):
        result = doctest.testmod(module)
        assert result.failed == 0, module.__name__
