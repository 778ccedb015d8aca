"""The run's Meshcat: one whose server thread leaves Ctrl-C to the main thread
(live_meshcat), the recording handed to it once the run has ended (publish_recording), and
the hold that keeps it serving a finished run (hold_viewer).

After the simulation the viewer is a view of the run, not the run: a Meshcat that fails
then (its server thread gone: every call raises RuntimeError) is a warning, and the run's
own ending (completed, stopped, interrupted) stands."""

import logging
import signal
import sys
import time

from pydrake.geometry import Meshcat

# The signals a viewer's server thread never takes (they are the main thread's: live_meshcat).
SERVER_BLOCKS = frozenset({signal.SIGINT, signal.SIGTERM})


def live_meshcat():
    """A Meshcat on localhost, without Drake's "listening" line (it is printed, with the
    URL, only when the viewer is live).

    Its server thread starts with SIGINT and SIGTERM blocked (a thread inherits the mask of
    the thread that starts it), so that Ctrl-C never lands in it: the kernel may deliver a
    process' signal to any thread that does not block it. Why it matters is a likely cause,
    not a proven one: a run on CI, sent Ctrl-C beside a live browser, exited 1 (a raised
    error) where it should have exited 130, and the viewer's calls after the simulation were
    the ones left unguarded. Once the server thread has ended, every Meshcat call raises
    "Meshcat's internal websocket thread exited unexpectedly"."""
    drake_log = logging.getLogger("drake")
    level = drake_log.level
    drake_log.setLevel(logging.WARNING)
    previous = signal.pthread_sigmask(signal.SIG_BLOCK, SERVER_BLOCKS) \
        if hasattr(signal, "pthread_sigmask") else None
    try:
        return Meshcat()
    finally:
        drake_log.setLevel(level)
        # A signal that came meanwhile is pending: unblocked, its handler runs here, in the
        # main thread (Ctrl-C: KeyboardInterrupt, the level already restored).
        if previous is not None:
            signal.pthread_sigmask(signal.SIG_SETMASK, previous)


def publish_recording(meshcat) -> bool:
    """Ends the recording and hands it to the viewer (and so to its StaticHtml); False, and
    a warning on stderr, where the viewer fails."""
    try:
        meshcat.StopRecording()
        meshcat.PublishRecording()
        return True
    except RuntimeError as e:
        print(f"warning: the recording was not published to the viewer ({e})",
              file=sys.stderr)
        return False


def hold_viewer(meshcat):
    """Keeps the live viewer serving the finished run (its recording replays from the
    Animations panel) until Ctrl-C, which ends it as a normal exit. A viewer that has failed
    is not held (a warning says so)."""
    try:
        url = meshcat.web_url()
    except RuntimeError as e:
        print(f"warning: the viewer is not held: it failed ({e})", file=sys.stderr)
        return
    print(f"Meshcat: {url} holds the run (replay it from the Animations "
          f"panel); Ctrl-C to close", file=sys.stderr, flush=True)
    try:
        while True:
            time.sleep(0.2)
    except KeyboardInterrupt:
        print("Meshcat: closed", file=sys.stderr)
