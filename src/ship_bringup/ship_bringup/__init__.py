"""Bring-up of the suite: run_mission, its processes and monitor, send_waypoints."""

from ship_common.interrupts import restore_ignored_sigint

restore_ignored_sigint()     # first: a SIGINT inherited as ignored is not lost during imports
