"""The long C++ calls release the GIL, so Python threads (a progress bar, a Dask
worker's heartbeat, a second simulation) keep running while they work.

The check does not time anything: the switch interval is raised so that the calling
thread never hands the GIL over on its own, and a watcher thread, which wakes every
0.2 ms, counts the wake-ups it gets *while* the C++ call is in progress. A call that
holds the GIL lets it count none; one that releases it lets it count many."""

from __future__ import annotations

import sys
import threading
import time

import numpy as np

import urbanflight as uf


def _wakeups_during(call) -> int:
    inside = threading.Event()
    done = threading.Event()
    count = [0]

    def watcher():
        while not done.is_set():
            if inside.is_set():
                count[0] += 1
            done.wait(0.0002)

    old = sys.getswitchinterval()
    t = threading.Thread(target=watcher)
    t.start()
    try:
        sys.setswitchinterval(1000.0)
        # A GIL request the watcher made under the old interval may still be pending
        # and would force one hand-over; a short sleep lets it resolve before counting.
        time.sleep(0.01)
        inside.set()
        call()
        inside.clear()
    finally:
        sys.setswitchinterval(old)
        done.set()
        t.join()
    return count[0]


def test_the_watcher_sees_nothing_while_python_holds_the_gil():
    # The oracle itself: a pure-Python busy loop of similar length never lets it in.
    def busy():
        x = 0
        for i in range(3_000_000):
            x += i
        return x

    assert _wakeups_during(busy) == 0


def test_multirotor_step_releases_the_gil():
    v = uf.vehicles.s1000()
    sim = uf.Multirotor(v, wind=uf.wind.Urban(), dt_s=0.001)
    sim.reset(position=[0.0, 0.0, 30.0])
    cmd = np.full(v.rotor_count, sim.hover_thrust_n)
    assert _wakeups_during(lambda: sim.step(cmd, steps=100_000)) >= 10


def test_closed_loop_tracking_releases_the_gil():
    traj = uf.plan([[0, 0, 10], [30, 0, 10], [30, 30, 12]])
    assert _wakeups_during(lambda: uf.track(traj, wind=uf.wind.Constant([3.0, 0.0, 0.0]))) >= 10
