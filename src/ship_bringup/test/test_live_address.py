"""run_mission --live: the address it prints is the one the live view logged."""

from ship_bringup.run_mission import live_address


def test_the_address_is_read_from_the_live_view_log(tmp_path):
    log = tmp_path / 'live_view.log'
    assert live_address(str(log)) is None                  # not started yet
    log.write_text('[INFO] [live_view]: starting\n')
    assert live_address(str(log)) is None                  # not listening yet
    log.write_text('[INFO] [live_view]: Foxglove WebSocket server on ws://127.0.0.1:40123\n')
    assert live_address(str(log)) == 'ws://127.0.0.1:40123'
