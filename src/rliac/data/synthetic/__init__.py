"""The synthetic building: rooms and corridors rendered as RGB-D sequences with exact
ground truth, in the file format of UW RGB-D Scenes v1.

One module per concept, from the files down to the rays:

========================  ==============================================================
``building``              the building's size and seed (:class:`SyntheticSpec`), its
                          sequences, and the files each one is written to
``layout``                where the table, objects, furniture, clutter and lights of a
                          room or corridor go (:func:`~layout.build_room`,
                          :func:`~layout.build_corridor`)
``objects``               the ground-truth objects (the dataset's categories, real sizes)
``furniture``             doors, posters, the wall display, office chairs
``materials``             colours, materials, and a room's colour design from its
                          difficulty
``parts``                 the triangle meshes a scene is made of, and wall frames
``camera_path``           the camera's arc around the table, or drive along the corridor
``render``                the scene model and its ray-cast RGB-D renderer
``sensor``                the Kinect v1 depth noise model
========================  ==============================================================

Calibration on real frames: the camera's distance and height, the room sizes, the object
sizes and counts, the depth range (``synthetic.max_depth_m``, 5 m) and the distortion
are set so that the median depth of a frame, the share of pixels with depth, the share
the depth segmentation labels salient, the share of object pixels and the depth noise on
the table are within +-30 % of those of the real frames 1-40 of ``meeting_small_1``
(``benchmarks/bench_realism.py`` prints them side by side).

What this package exports is that of :mod:`rliac.data.synthetic.building`.
"""

from rliac.data.synthetic.building import *  # noqa: F403
from rliac.data.synthetic.building import __all__  # noqa: F401
