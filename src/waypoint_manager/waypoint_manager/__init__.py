"""Waypoint manager: the path and the ship's place on it."""
