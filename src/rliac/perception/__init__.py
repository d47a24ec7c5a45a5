"""Perception: camera poses, depth segmentation, colour features, regions."""
