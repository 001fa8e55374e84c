"""Sliding-mode heading autopilot (paper section 4)."""

from ship_common.interrupts import restore_ignored_sigint

restore_ignored_sigint()     # first: a SIGINT inherited as ignored is not lost during imports
