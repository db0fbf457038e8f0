"""The command line runs on one BLAS thread unless the user chose a number (cli/threads.py)."""

from armrank.cli.threads import THREAD_VARS, one_blas_thread


def test_one_thread_when_nothing_is_set():
    env: dict[str, str] = {"PATH": "/bin"}
    assert one_blas_thread(env)
    assert all(env[k] == "1" for k in THREAD_VARS)


def test_a_users_choice_is_kept():
    for var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "GOTO_NUM_THREADS"):
        env = {var: "2"}
        assert not one_blas_thread(env)
        assert env == {var: "2"}


def test_the_command_sets_it_before_numpy_loads():
    """``armrank`` in a fresh process: numpy is not loaded by importing the command line, and ``main`` sets the
    variables (OpenBLAS reads them when numpy loads it, inside the command)."""
    import os
    import subprocess
    import sys

    env = {k: v for k, v in os.environ.items() if not k.endswith(("_NUM_THREADS", "_MAXIMUM_THREADS"))}
    code = ("import os, sys\nfrom armrank.cli import main as m\nassert 'numpy' not in sys.modules\n"
            "sys.argv = ['armrank', '--help']\ntry:\n    m.main()\nexcept SystemExit:\n    pass\n"
            "print('threads', os.environ.get('OPENBLAS_NUM_THREADS'))")
    out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, check=True).stdout
    assert out.splitlines()[-1] == "threads 1"
