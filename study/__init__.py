"""Tasks, participants, the trial loop, protocols, the runner and the ``sari`` CLI."""
