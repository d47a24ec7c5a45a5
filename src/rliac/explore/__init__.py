"""Exploration: choosing where the robot goes and when it learns."""
