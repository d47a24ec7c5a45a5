"""rliac: RL-IAC, online visual saliency learning by a curious mobile robot.

Reproduction of Craye, Filliat & Goudou, "Environment exploration for object-based
visual saliency learning" / "RL-IAC", IROS 2016, as an importable package and a
Snakemake workflow.  Stages talk through files; each file format has one module
in :mod:`rliac.formats`.
"""

__version__ = "0.1.0"
