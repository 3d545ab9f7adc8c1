"""Pictures of recorded trials for the LeRobot export's video feature (``sari export --video``).

:class:`RenderedTrials` is an :class:`analysis.export.video.FrameSource`: for
each exported frame it poses the scene as the trial was at the *start* of that
step (the trial's ``q_start`` for the first frame, the previous step's
recorded pose after it: the state ``observation.state`` gives) and renders it
headless with PyBullet's TinyRenderer, without any caption (the pictures are
observations, not a replay for people; :func:`study.replay.replay_gif` is).
One scene serves every trial of the run, which has one layout.

TinyRenderer takes about 0.1-0.2 s per 320x240 picture on a busy 2-core
machine, so a new picture is rendered every :data:`RENDER_EVERY` frames (10 per
second at 50 fps) and held for the frames between: the video still has one
picture per frame, as LeRobot reads it, and a frame's picture is at most
``RENDER_EVERY - 1`` steps old.
"""

from __future__ import annotations

from collections.abc import Iterator
from pathlib import Path

import numpy as np

from analysis.schema import N_JOINTS, vector_columns
from robot.render import Camera, render
from robot.scene import Scene, SceneConfig
from study.replay.player import GRIPPER_OPEN, Replayer
from study.replay.recorded_trial import RecordedTrial

WIDTH, HEIGHT = 320, 240
"""Size of the exported pictures [px] (even, as yuv420p needs)."""

RENDER_EVERY = 5
"""Frames per rendered picture (the picture is held over the frames between)."""


class RenderedTrials:
    """Rendered pictures of a run's recorded trials, one per exported frame.

    Args:
        run: The run folder.
        width: Picture width [px].
        height: Picture height [px].
        every: Frames per rendered picture (1: a picture of every frame).
    """

    def __init__(
        self, run: str | Path, width: int = WIDTH, height: int = HEIGHT, every: int = RENDER_EVERY
    ) -> None:
        from analysis.load import load

        self.run = Path(run)
        self.width, self.height = int(width), int(height)
        if every < 1:
            raise ValueError(f"every must be >= 1 frame, got {every}")
        self.every = int(every)
        self._recorded = load(self.run)
        self._config = SceneConfig.from_mapping(self._recorded.protocol.get("scene") or {})
        self._camera = Camera(width=self.width, height=self.height)
        self._scene: Scene | None = None

    def _trial(self, participant: str, trial_id: str) -> RecordedTrial:
        trials = self._recorded.all_trials
        rows = trials[
            (trials["participant"].astype(str) == participant)
            & (trials["trial_id"].astype(str) == trial_id)
        ]
        row = {str(k): v for k, v in rows.iloc[0].items()}
        steps = self._recorded.steps_of(participant)
        steps = steps[steps["trial_id"].astype(str) == trial_id].reset_index(drop=True)
        return RecordedTrial(self.run, row, steps, self._config)

    def frames(self, participant: str, trial_id: str, count: int) -> Iterator[np.ndarray]:
        """``count`` pictures of the trial: the pose at the start of its steps (held, see above)."""
        if self._scene is None:
            self._scene = Scene(self._config)
        trial = self._trial(participant, trial_id)
        player = Replayer(self._scene, trial)
        start = np.array([trial.row[c] for c in vector_columns("q_start", N_JOINTS)], float)
        picture = np.zeros((self.height, self.width, 3), dtype=np.uint8)
        for k in range(count):
            if k % self.every == 0:
                if k == 0:
                    self._scene.panda.reset(start, gripper=GRIPPER_OPEN)
                else:
                    player.pose(k - 1)
                picture = render(self._scene.client, self._camera)
            yield picture

    def close(self) -> None:
        """Close the scene (idempotent)."""
        if self._scene is not None:
            self._scene.close()
            self._scene = None
