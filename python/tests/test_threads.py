"""Long calls release the GIL, run from two threads at once, and stop on Ctrl-C."""

import os
import signal
import subprocess
import sys
import textwrap
import threading

import numpy as np

import sphstab

MAP = dict(spacing=np.linspace(0.3, 2.0, 400), stress=np.linspace(-0.5, 0.5, 100), k_samples=512)


def test_other_python_threads_run_during_a_map():
    # While the map runs in a worker thread, this thread must be able to take the GIL and
    # record that the map had started but not finished. With the GIL held for the whole
    # call that is impossible: this thread would only run before the call or after it.
    started, finished = threading.Event(), threading.Event()
    result = {}

    def work():
        result["map"] = sphstab.growth_map("cubic-spline", progress=lambda d, t: started.set(), **MAP)
        finished.set()

    t = threading.Thread(target=work)
    t.start()
    assert started.wait(60)
    ran_during_call = not finished.is_set()
    t.join()
    assert ran_during_call
    assert result["map"]["growth_rate"].shape == (1, 400, 100)


def test_two_threads_at_once_give_the_serial_results():
    args = [("cubic-spline", 0.9), ("wendland-c2", 1.2)]
    serial = [sphstab.dispersion(np.linspace(0.1, 3.1, 64), kernel=k, spacing=q, stress=0.2)
              for k, q in args]
    out = [None, None]

    def work(i):
        k, q = args[i]
        for _ in range(20):
            out[i] = sphstab.dispersion(np.linspace(0.1, 3.1, 64), kernel=k, spacing=q, stress=0.2)

    threads = [threading.Thread(target=work, args=(i,)) for i in range(2)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    for a, b in zip(serial, out):
        np.testing.assert_array_equal(a["omega2"], b["omega2"])


def test_ctrl_c_stops_a_long_map_with_keyboard_interrupt():
    # A child process starts a map that takes tens of seconds, sends itself SIGINT after the
    # first rows, and must leave the call with KeyboardInterrupt, well before the map's end.
    code = textwrap.dedent(
        """
        import os, signal, time, numpy as np, sphstab
        # Python installs KeyboardInterrupt only where SIGINT is not ignored at startup (a
        # background job of a shell without job control inherits SIG_IGN): install it here.
        signal.signal(signal.SIGINT, signal.default_int_handler)
        sent = []
        def tick(done, total):
            if not sent:
                sent.append(time.monotonic())
                os.kill(os.getpid(), signal.SIGINT)
        try:
            sphstab.growth_map("cubic-spline", spacing=np.linspace(0.3, 2.0, 4000),
                               stress=np.linspace(-0.5, 0.5, 200), k_samples=1024, progress=tick)
            print("finished")
        except KeyboardInterrupt:
            print(f"interrupted {time.monotonic() - sent[0]:.3f}")
        """
    )
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, r.stderr
    word, seconds = r.stdout.split()
    assert word == "interrupted"
    # A row of 200 stresses x 1024 k takes milliseconds; the stop is seen within one poll
    # (20 ms) plus the rows in flight.
    assert float(seconds) < 5.0
