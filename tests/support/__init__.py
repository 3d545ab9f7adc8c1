"""Helpers of the test suite that are not tests.

- :mod:`support.smoke_run`: the session's smoke run and small synthetic run folders.
- :mod:`support.runner_writer`, :mod:`support.store_writer`: scripts the kill tests run
  as subprocesses (a run, a store) so that they can be killed with SIGKILL.
- :mod:`support.assist_data`: synthetic interactions for the learners' tests.
- :mod:`support.xvfb`: a private X server for the GUI tests.
- :mod:`support.numerics`: the CPU code paths the golden arrays were written with, pinned.
- ``protocols_bad/``: malformed protocols, one mistake each, for the loader's error table.
"""
