"""Sliding-mode heading autopilot (paper section 4)."""
