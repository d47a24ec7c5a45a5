"""Strategies and motivations added as files of their own.

A module ``src/rliac/explore/strategy_<name>.py`` or ``motivation_<name>.py`` (or any
module named in the environment variable ``RLIAC_PLUGINS``, comma-separated) is
imported before a simulation looks its strategy and motivation up, so that its
``@register_strategy`` (:mod:`rliac.explore.strategies`) / ``@register_motivation``
(:mod:`rliac.explore.motivations`) classes are available by name: adding one is one new
file and one configuration entry.
"""

from __future__ import annotations

import importlib
import os
import pkgutil

import rliac.explore as _pkg

PREFIXES = ("strategy_", "motivation_")


def load_plugins() -> list[str]:
    """Import every plugin module; return their names."""
    names = [
        f"{_pkg.__name__}.{m.name}"
        for m in pkgutil.iter_modules(_pkg.__path__)
        if m.name.startswith(PREFIXES)
    ]
    names += [n.strip() for n in os.environ.get("RLIAC_PLUGINS", "").split(",") if n.strip()]
    for name in names:
        importlib.import_module(name)
    return names
