"""Simulated Esso Osaka (1:100), 3-DOF, with ocean current."""

from ship_common.interrupts import restore_ignored_sigint

restore_ignored_sigint()     # first: a SIGINT inherited as ignored is not lost during imports
