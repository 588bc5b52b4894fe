"""One improvement chain in a process of its own (``python -m cpfleet.planning.chain_process``).

:func:`cpfleet.planning.improve.improve_schedule` with ``workers = k > 1``
starts ``k - 1`` of these.  A plain interpreter running this module, not a
:mod:`multiprocessing` child, so that the caller's main module is never
imported again: a script that calls :func:`cpfleet.solve` needs no
``if __name__ == "__main__":`` guard.

Protocol
--------
* **stdin**: an 8-byte big-endian length, then that many bytes of a pickled
  ``dict`` of :func:`~cpfleet.planning.improve.run_chain`'s keyword
  arguments.  After that, any further byte, or the end of the stream (the
  caller closed it or died), asks the chain to stop: it returns its best so far.
* **stdout**: the pickled :class:`~cpfleet.planning.improve.ChainOutcome`.
* **exit status** 0; anything else means the chain failed, and stderr says why.

The process ignores SIGINT: the caller handles Ctrl-C and then stops it
through stdin.
"""

from __future__ import annotations

import os
import pickle
import signal
import sys
import threading

_STDIN = 0  # read unbuffered: a buffered reader's lock would stall shutdown


def _read_exactly(size: int) -> bytes:
    parts: list[bytes] = []
    got = 0
    while got < size:
        chunk = os.read(_STDIN, min(size - got, 1 << 20))
        if not chunk:
            raise EOFError(f"stdin ended after {got} of {size} bytes")
        parts.append(chunk)
        got += len(chunk)
    return b"".join(parts)


def main() -> int:
    """Read the arguments, run the chain, write its outcome; the exit status."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    from cpfleet.planning.improve import run_chain

    size = int.from_bytes(_read_exactly(8), "big")
    arguments = pickle.loads(_read_exactly(size))
    stop = threading.Event()

    def watch() -> None:
        os.read(_STDIN, 1)  # a byte, or the end of the stream
        stop.set()

    threading.Thread(target=watch, name="stop-watch", daemon=True).start()
    outcome = run_chain(**arguments, should_stop=stop.is_set)
    sys.stdout.buffer.write(pickle.dumps(outcome, protocol=pickle.HIGHEST_PROTOCOL))
    sys.stdout.buffer.flush()
    return 0


if __name__ == "__main__":
    sys.exit(main())
