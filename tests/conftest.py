"""Shared test set-up: generated parts go to a fresh cache per test session."""

import os
import tempfile

# Set before any test imports drake_polish.part's users, and inherited by the processes
# the sweep tests start: no test reads a part another session generated.
os.environ.setdefault("DRAKE_POLISH_CACHE", tempfile.mkdtemp(prefix="drake_polish_cache-"))
