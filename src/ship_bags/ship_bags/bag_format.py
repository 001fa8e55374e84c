"""
The names the suite's bag writer, reader and tools share (docs/bags.md).

:class:`BagError` is what every bag tool raises for a bag it cannot write or read (one line
for the user); :data:`SCENARIO_RECORD` names the MCAP metadata record that stores the
scenario; :data:`MCAP_MAGIC` starts (and ends) every MCAP file.
"""

#: Name of the MCAP metadata record with the scenario (file text, parameters, version).
SCENARIO_RECORD = 'vf_path_following/scenario'
MCAP_MAGIC = b'\x89MCAP0\r\n'


class BagError(Exception):
    """A bag that cannot be written or read: the message is one line for the user."""
