"""The artificial building: navigation graphs from region tables (paper, Section IV-A).

Each room holds one video sequence, whose regions (:mod:`rliac.formats.regions`) become
the room's nodes; a corridor with nothing salient joins the rooms.  Two variants, as in
the paper (Section IV-C): ``short``, a corridor of two regions between the two rows of
rooms (Fig. 4), and ``long``, the same building with the corridor stretched along the
rows of rooms so that about half of all regions are corridor.

Building description
--------------------
A JSON-able dict (the ``building`` configuration section); every key but ``rooms`` has
a default (:data:`DEFAULTS`), unknown keys are refused::

    {"rooms": [{"sequence": "room1_1", "cell": [0, 0]},
               {"sequence": "room2_1", "cell": [1, 0]},
               {"sequence": "room3_1", "cell": [0, 1]}],
     "doors": [["room1_1", "room2_1"]],
     "room_size_m": 4.0, "fill": 0.8,
     "corridor": {"sequences": ["background_1"], "width_m": 2.0, "short_nodes": 2,
                  "long_fraction": 0.5, "long_spacing_m": 1.0},
     "speed_m_s": 0.25, "stay_distance_m": 1.0}

``rooms``
    One entry per room, in learner order: ``sequence`` (the room's region table),
    ``cell`` ``[col, row]`` its place on the grid: ``col`` = 0, 1, ... from the left,
    ``row`` 0 above the corridor or 1 below it.  Optional ``name`` (the learner's
    name; default the sequence).  Cells and sequences must be distinct.
``doors``
    ``[[sequence_a, sequence_b], ...]``: doors between rooms (any two distinct rooms;
    normally side by side in a row).  Every room also has a door to the corridor; it
    needs no entry.
``room_size_m``
    Side of a grid cell, i.e. of a room (m).
``fill``
    Fraction of the cell the room's regions may span: a room's centroids, centred on
    their mean, are shrunk (never enlarged) to fit a square of side
    ``fill * room_size_m`` centred in the cell.
``corridor.sequences``
    Sequences (region tables) supplying the corridor's frames.  Their regions with
    training frames, in sequence then region order, are dealt to the corridor nodes
    from left to right, cycling when there are more nodes than regions (so several
    corridor nodes may share one region's frames).
``corridor.width_m``
    Distance between the two rows of rooms; the corridor's centre line is at ``y = 0``.
``corridor.short_nodes``
    Number of corridor nodes of the ``short`` variant (the paper: 2).
``corridor.long_fraction``
    Fraction of corridor nodes in the ``long`` variant: ``C = round(R * f / (1 - f))``
    corridor nodes for ``R`` room nodes (0.5: as many corridor as room nodes).
``corridor.long_spacing_m``
    Minimum spacing of the ``long`` variant's corridor nodes; the columns of rooms are
    moved apart (corridor between them) until the corridor is long enough.
``speed_m_s``
    Robot speed (m/s) turning distances into travel times.
``stay_distance_m``
    Distance driven by ``stay`` (moving to another position inside the region: the
    paper picks a new random position in the region).  The default 1 m at 0.25 m/s
    gives 4 s, the authors' stay time.

The package holds one idea per module: :mod:`rliac.building.spec` (the description, its
defaults from the configuration schema, the default layout), :mod:`rliac.building.graph`
(the navigation graph, :func:`build_graph`, described below) and
:mod:`rliac.building.figure` (Fig. 4, :func:`plot_graph`).

How the graph is laid out and its edges made: :mod:`rliac.building.graph`.
"""

from rliac.building.figure import plot_graph
from rliac.building.graph import build_graph
from rliac.building.spec import DEFAULTS, VARIANTS, default_building

__all__ = ["DEFAULTS", "VARIANTS", "build_graph", "default_building", "plot_graph"]
