"""Thin command-line entry points; each parses its config and calls one function below it.

Every entry point imports this package before anything imports numba, so it sets numba's thread
pool here: one thread per process unless ``NUMBA_NUM_THREADS`` is set in the environment.
Numba's default, one worker per core in every process, makes two runs side by side several
times slower each (``make bench-training``'s ``side_by_side`` rows).
"""

import os

os.environ.setdefault("NUMBA_NUM_THREADS", "1")
