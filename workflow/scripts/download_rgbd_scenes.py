"""Snakemake adapter: download and extract UW RGB-D Scenes v1 (rliac.data.download).

Writes a receipt (the output) next to the extraction folder: the folder's own record
of the extraction (rliac.data.download.MARKER) and the dataset root in it.
"""

import json
import sys
from pathlib import Path

# Use the rliac package of this checkout (also when run in a conda environment).
sys.path.insert(0, str(Path(snakemake.scriptdir).parents[1] / "src"))  # noqa: F821

import rliac.config
from rliac.atomic import write_text
from rliac.data.download import MARKER, Archive, fetch_dataset
from rliac.logs import run_script


def main(snakemake, logger):
    archives = [Archive(a["url"], a.get("sha256")) for a in snakemake.params.archives]
    # The configured sequences are checked in the extracted tree, but they are read from
    # the configuration rather than declared as params: changing them must not extract
    # the dataset again (the manifest rule, which declares them, checks them as well).
    expected = [(seq, role) for _, seq, role in rliac.config.sequences(snakemake.config)]
    dest = Path(snakemake.params.download_dir)
    root = fetch_dataset(
        archives,
        dest,
        Path(snakemake.params.cache_dir),
        timeout_s=snakemake.params.timeout_s,
        expected=expected,
        logger=logger,
    )
    receipt = json.loads((dest / MARKER).read_text(encoding="utf-8"))
    for key in ("files", "folders"):  # the extraction's list of what it wrote stays there
        receipt.pop(key, None)
    receipt["download_dir"] = str(dest)
    receipt["dataset_root"] = str(root)
    write_text(snakemake.output[0], json.dumps(receipt, indent=1, sort_keys=True) + "\n")


run_script(snakemake, main)  # noqa: F821
