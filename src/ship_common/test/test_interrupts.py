"""SIGINT/SIGTERM in a tool's main: one line and 130/143, whatever exception it raised."""

import os
import signal

import pytest

from ship_common import interrupts


@pytest.mark.parametrize('sig, status', [(signal.SIGINT, 130), (signal.SIGTERM, 143)])
def test_a_signal_ends_main_with_its_status_and_one_line(sig, status, capsys):
    @interrupts.interruptible('tool')
    def main():
        os.kill(os.getpid(), sig)
        while True:      # the handler raises at the next bytecode
            pass
    assert main() == status
    assert capsys.readouterr().err == 'tool: interrupted (%s)\n' % signal.Signals(sig).name


def test_whatever_the_signal_turned_into_counts_as_the_signal(capsys):
    """rclpy's conversion turns KeyboardInterrupt into RuntimeError: still 130, one line."""
    @interrupts.interruptible('tool')
    def main():
        try:
            os.kill(os.getpid(), signal.SIGINT)
            while True:
                pass
        except KeyboardInterrupt:
            raise RuntimeError('Unable to convert call argument') from None
    assert main() == 130
    assert capsys.readouterr().err == 'tool: interrupted (SIGINT)\n'


def test_a_second_signal_during_clean_up_does_not_cut_it_short(capsys):
    done = []

    @interrupts.interruptible('tool')
    def main():
        try:
            os.kill(os.getpid(), signal.SIGINT)
            while True:
                pass
        finally:
            os.kill(os.getpid(), signal.SIGTERM)    # remembered, not raised
            sum(range(1000))
            done.append(True)
    assert main() == 130 and done == [True]


def test_no_signal_no_change_and_the_handlers_are_put_back():
    before = signal.getsignal(signal.SIGINT), signal.getsignal(signal.SIGTERM)

    @interrupts.interruptible('tool')
    def main(code):
        if code == 'boom':
            raise ValueError('a real bug')
        if code == 'exit':
            raise SystemExit(2)
        return code
    assert main(5) == 5
    with pytest.raises(ValueError, match='a real bug'):
        main('boom')
    with pytest.raises(SystemExit):
        main('exit')
    assert (signal.getsignal(signal.SIGINT), signal.getsignal(signal.SIGTERM)) == before


def test_an_inherited_ignored_sigint_is_restored():
    old = signal.signal(signal.SIGINT, signal.SIG_IGN)
    try:
        previous = interrupts.install()
        assert signal.getsignal(signal.SIGINT) is interrupts._on_signal
        interrupts.restore(previous)
        assert signal.getsignal(signal.SIGINT) == signal.SIG_IGN
    finally:
        signal.signal(signal.SIGINT, old)


def test_a_signal_inside_a_deferred_block_is_raised_after_it():
    previous = interrupts.install()
    done = []
    try:
        with pytest.raises(KeyboardInterrupt):
            with interrupts.deferred():
                with interrupts.deferred():
                    signal.raise_signal(signal.SIGINT)
                    done.append('inner')        # the handler ran above: nothing raised
                done.append('outer')
            done.append('after')                # not reached: raised at the block's end
        assert done == ['inner', 'outer']
        assert interrupts.signal_seen() == signal.SIGINT
    finally:
        interrupts.restore(previous)


def test_a_deferred_block_ending_with_its_own_error_keeps_it():
    previous = interrupts.install()
    try:
        with pytest.raises(ValueError):
            with interrupts.deferred():
                signal.raise_signal(signal.SIGTERM)
                raise ValueError('the block failed')
        with interrupts.deferred():
            pass                                # the signal is not raised again later
        assert interrupts.signal_seen() == signal.SIGTERM
    finally:
        interrupts.restore(previous)


def test_the_noting_handler_never_raises():
    previous = interrupts.install(raising=False)
    try:
        signal.raise_signal(signal.SIGINT)
        signal.raise_signal(signal.SIGTERM)
        assert interrupts.signal_seen() == signal.SIGINT
    finally:
        interrupts.restore(previous)
