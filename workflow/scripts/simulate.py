"""The command of one exploration job (rules simulate and simulate_scenario): a run, or
for a scenario a copy of the base run when the scenario's conditional keys decided
nothing in it (rliac.scenarios), run by the warm worker when there is one
(rliac.worker), else in this process. A shell command, not a Snakemake script, so that
no job imports snakemake.script (rliac.explore.run_command):

    python workflow/scripts/simulate.py REQUEST_JSON --graph G --frames F... \
        --centroids C... --samples S... --table T --mcap M --log FILE
"""

import sys
from pathlib import Path

# Use the rliac package of this checkout (also when run in a conda environment).
sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "src"))

from rliac.explore.run_command import main

main()
