"""Write the small sari and DAgger checkpoints of this folder with an older tree's code.

Run from a checkout of the commit the checkpoints come from (76a741a, whose learner
configs had the training recipe's fields flat), with this repository's ``tests`` on
the path for the test data:

    PYTHONPATH=<old checkout>:<this repo>/tests python make.py <folder>
"""

import sys
from pathlib import Path

import numpy as np
from support.assist_data import dataset, replayed

from assist.dagger import DAgger, DaggerConfig
from assist.sari import SariAssistant, SariConfig


def main(out: Path) -> None:
    """Fit, save and roll out both learners."""
    out.mkdir(parents=True, exist_ok=True)
    data = dataset(per_goal=2, seed=0)
    sizes = {"steps": 30, "disc_steps": 20, "warm_steps": 5, "hidden": 16, "decoder_hidden": 16}
    recipe = {"lr": 2e-3, "state_noise": 0.1, "trainer": "lean"}
    sari = SariAssistant(SariConfig(**sizes, **recipe, seed=5))
    sari.fit(data)
    sari.save(out / "main_sari.pt")
    dagger = DAgger(DaggerConfig(steps=30, hidden=16, lr=2e-3, correction_gain=1.5, seed=5))
    dagger.fit(data)
    dagger.save(out / "main_dagger.pt")
    sa, sb = replayed(sari, data[0])
    da, db = replayed(dagger, data[0])
    np.savez(out / "main_checkpoints_rollouts.npz", sari_a=sa, sari_b=sb, dagger_a=da, dagger_b=db)


if __name__ == "__main__":
    main(Path(sys.argv[1]))
