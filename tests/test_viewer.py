"""runs.viewer: the run's Meshcat leaves Ctrl-C to the main thread."""

import signal
import threading
from pathlib import Path

import pytest

from drake_polish.runs.viewer import SERVER_BLOCKS, live_meshcat

TASKS = Path("/proc/self/task")


def _blocked(tid: int) -> int:
    """A thread's blocked-signal mask (Linux's /proc: SigBlk, hexadecimal)."""
    for line in (TASKS / str(tid) / "status").read_text().splitlines():
        if line.startswith("SigBlk:"):
            return int(line.split()[1], 16)
    raise AssertionError(f"no SigBlk for thread {tid}")


@pytest.mark.skipif(not TASKS.is_dir(), reason="reads the threads' masks from Linux's /proc")
def test_the_viewers_server_thread_blocks_ctrl_c_and_the_main_thread_does_not():
    """Every thread Meshcat starts blocks SIGINT and SIGTERM (so the kernel delivers them to
    the main thread, whose handler raises KeyboardInterrupt); the main thread's own mask is
    as it was."""
    assert threading.current_thread() is threading.main_thread()
    before = {int(t.name) for t in TASKS.iterdir()}
    mask_before = signal.pthread_sigmask(signal.SIG_BLOCK, [])
    meshcat = live_meshcat()
    try:
        started = {int(t.name) for t in TASKS.iterdir()} - before
        assert started, "Meshcat started no thread"
        for tid in started:
            try:
                mask = _blocked(tid)
            except FileNotFoundError:  # a thread that has already ended
                continue
            for signum in SERVER_BLOCKS:
                assert mask & (1 << (signum - 1)), (tid, signal.Signals(signum).name)
        assert signal.pthread_sigmask(signal.SIG_BLOCK, []) == mask_before
        assert signal.SIGINT not in mask_before
    finally:
        del meshcat


class _FailedViewer:
    """What every call of a Meshcat whose server thread has ended does (pydrake raises
    RuntimeError: "Meshcat's internal websocket thread exited unexpectedly"); Drake offers
    no way to end the thread from Python."""

    def __getattr__(self, name):
        def call(*args, **kwargs):
            raise RuntimeError("Meshcat's internal websocket thread exited unexpectedly")
        return call


def test_a_failed_viewer_after_the_run_is_a_warning_not_a_crash(capsys):
    """The recording's hand-over and the hold: a warning each, nothing raised (the run's own
    ending stands: an interrupted run still exits 130, a completed one 0)."""
    from drake_polish.runs.viewer import hold_viewer, publish_recording
    assert publish_recording(_FailedViewer()) is False
    hold_viewer(_FailedViewer())  # returns at once: nothing is held
    err = capsys.readouterr().err
    assert "warning: the recording was not published to the viewer (Meshcat's internal" in err
    assert "warning: the viewer is not held: it failed" in err


def test_a_working_viewer_takes_the_recording_without_a_warning(capsys):
    from drake_polish.runs.viewer import publish_recording
    meshcat = live_meshcat()
    meshcat.StartRecording()
    assert publish_recording(meshcat) is True
    assert "warning" not in capsys.readouterr().err
