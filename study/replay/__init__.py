"""Recorded trials shown again, in the scene, from their recorded joint positions.

Inside: ``recorded_trial`` (:func:`load_trial` reads one trial of a run folder) and
``player`` (:class:`Replayer` poses the scene step by step; :func:`replay_gif`
writes the annotated pictures as a GIF, :func:`replay_gui` plays them in the
window); ``video`` (:class:`~study.replay.video.RenderedTrials`, the pictures of
``sari export --video``).
"""

from __future__ import annotations

from study.replay.player import Replayer, caption, replay_gif, replay_gui
from study.replay.recorded_trial import RecordedTrial, load_trial

__all__ = ["RecordedTrial", "Replayer", "caption", "load_trial", "replay_gif", "replay_gui"]
