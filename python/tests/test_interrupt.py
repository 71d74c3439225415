"""Ctrl-C stops a run, a study or a long step within 0.2 s and keeps what was computed;
the GIL is released while the library works."""

import os
import signal
import threading
import time

import pytest

import cosim
from test_sweep import STUDY


@pytest.fixture(autouse=True)
def python_handles_ctrl_c():
    """Python's own SIGINT handler for each test: a process started in the background by a
    non-interactive shell inherits SIGINT ignored, and then no Ctrl-C reaches the library."""
    before = signal.signal(signal.SIGINT, signal.default_int_handler)
    yield
    signal.signal(signal.SIGINT, before)


def interrupt_after(seconds):
    """Sends SIGINT to this process after `seconds`; the moment it was sent."""
    sent = {}

    def send():
        time.sleep(seconds)
        sent["at"] = time.monotonic()
        os.kill(os.getpid(), signal.SIGINT)

    threading.Thread(target=send, daemon=True).start()
    return sent


# Long enough that no machine gets there in 0.3 s, short enough that a missed interrupt
# fails the test instead of recording rows until the machine runs out of memory (100000 s
# once did: 10^8 rows).
LONG_RUN = 3000


def test_ctrl_c_stops_a_run_and_keeps_its_rows():
    sent = interrupt_after(0.3)
    with pytest.raises(cosim.Interrupted) as raised:
        cosim.run(stop_time=LONG_RUN)
    latency = time.monotonic() - sent["at"]
    assert latency < 0.2, latency
    assert isinstance(raised.value, KeyboardInterrupt)
    assert str(raised.value).startswith("interrupted at t = ")
    partial = raised.value.partial
    assert partial.rows > 100 and partial.time[-1] < LONG_RUN


def test_ctrl_c_stops_a_study_and_keeps_the_runs_before():
    study = dict(STUDY, stop_time=300.0)
    study.pop("stop_when")
    sent = interrupt_after(0.5)
    with pytest.raises(cosim.Interrupted) as raised:
        cosim.sweep(study, jobs=2, progress=False)
    assert time.monotonic() - sent["at"] < 0.2
    partial = raised.value.partial
    assert list(partial["run"]) == list(range(len(partial))), "the rows kept are the first runs, in order"
    assert str(raised.value) == "interrupted: the rows of the first %d of 18 runs are written" % len(partial)


def test_ctrl_c_stops_a_long_step():
    system = cosim.System(stop_time=LONG_RUN)
    sent = interrupt_after(0.3)
    with pytest.raises(KeyboardInterrupt):
        system.step(10**9)
    assert time.monotonic() - sent["at"] < 0.2
    assert system.time > 0
    system.step(5)  # the system is still usable
    system.terminate()


def test_other_threads_run_while_a_run_steps():
    counted = []
    done = threading.Event()

    def count():
        while not done.is_set():
            counted.append(1)
            time.sleep(0.001)

    counter = threading.Thread(target=count)
    counter.start()
    started = time.monotonic()
    cosim.run(stop_time=200)
    elapsed = time.monotonic() - started
    done.set()
    counter.join()
    assert elapsed > 0.1, "the run must last long enough to tell"
    assert len(counted) > elapsed * 200, (len(counted), elapsed)
