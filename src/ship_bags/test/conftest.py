"""Fixtures of the ship_bags tests."""

import builtins
import errno

import pytest


class FullDisk:
    """A raw .mcap file that takes ``room`` bytes, then fails like a full disk (ENOSPC)."""

    def __init__(self, path, room):
        self.f = builtins.open(path, 'wb', buffering=0)
        self.room = room

    def write(self, data):
        if len(data) > self.room:
            self.f.write(bytes(data[:self.room]))
            self.room = 0
            raise OSError(errno.ENOSPC, 'No space left on device')
        self.room -= len(data)
        return self.f.write(data)

    def flush(self):
        pass

    def tell(self):
        return self.f.tell()

    def close(self):
        self.f.close()


@pytest.fixture
def full_disk(monkeypatch):
    """Return ``fill(room)``: from then on BagWriter's .mcap files hold ``room`` bytes."""
    from ship_bags import bag_writer

    def fill(room):
        def fake_open(path, mode='r', *args, **kw):
            if str(path).endswith('.mcap'):
                return FullDisk(path, room)
            return builtins.open(path, mode, *args, **kw)
        monkeypatch.setattr(bag_writer, 'open', fake_open, raising=False)
    return fill
