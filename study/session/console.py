"""The experimenter's terminal: prompts to one text stream, answers read from another.

A :class:`Console` asks one question at a time and reads one line per answer.
Answers are stripped and matched without regard to case; an answer it does not
know is reported and the question asked again, as is a survey answer that is
not a whole number in range. End of input is always reported to the caller as
``None``, never guessed into an answer.
"""

from __future__ import annotations

import re
from collections.abc import Mapping
from typing import TextIO

from study.protocol import Survey

_INTEGER = re.compile(r"[+-]?[0-9]+")

SurveyRow = dict[str, str | float]
"""One answered survey item: ``scale``, ``item`` (e.g. ``prefer_2``) and ``value``."""


class Console:
    """Prompts to ``stdout``, the experimenter's answers from ``stdin``, one per line.

    Args:
        stdin: Where the answers come from.
        stdout: Where prompts and messages go (flushed at every line).
    """

    def __init__(self, stdin: TextIO, stdout: TextIO) -> None:
        self.stdin, self.stdout = stdin, stdout

    def say(self, text: str) -> None:
        """Write one message."""
        print(text, file=self.stdout, flush=True)

    def ask(self, prompt: str) -> str | None:
        """The next answer, stripped, or None at the end of input."""
        self.say(prompt)
        line = self.stdin.readline()
        return None if line == "" else line.strip()

    def choose(self, prompt: str, answers: Mapping[str, str], hint: str) -> str | None:
        """Ask until the answer is one of ``answers``; the choice it stands for, or None.

        Args:
            prompt: The question, with the answers it takes.
            answers: Lower-case answer -> choice (``""`` is Enter alone).
            hint: What to press, told after an unknown answer.

        Returns:
            The chosen value of ``answers``, or None at the end of input.
        """
        while True:
            answer = self.ask(prompt)
            if answer is None:
                return None
            choice = answers.get(answer.lower())
            if choice is not None:
                return choice
            self.say(f"  unknown answer {answer!r}: {hint}")

    def whole_number(self, label: str, low: int, high: int) -> int | None:
        """Ask for a whole number in ``[low, high]`` until one is given; None at end of input."""
        while True:
            answer = self.ask(f"  {label} [{low}-{high}]")
            if answer is None:
                return None
            if _INTEGER.fullmatch(answer) and low <= int(answer) <= high:
                return int(answer)
            self.say(f"  {answer!r} is not a whole number from {low} to {high}; answer again")

    def survey(self, participant: str, survey: Survey) -> list[SurveyRow] | None:
        """Ask every item, show the answers, and ask again until the experimenter records them.

        Returns:
            One row per item in the survey's order, or None at the end of input
            (nothing is recorded then).
        """
        span = f"a whole number from {survey.low} to {survey.high}"
        self.say(f"\nSurvey of {participant}: {survey.items} items, each {span}.")
        while True:
            rows: list[SurveyRow] = []
            for scale, n in survey.scales.items():
                for i in range(n):
                    item = f"{scale}_{i + 1}"
                    label = f"{item} ({scale}, item {i + 1} of {n})"
                    value = self.whole_number(label, survey.low, survey.high)
                    if value is None:
                        return None
                    rows.append({"scale": scale, "item": item, "value": float(value)})
            summary = ", ".join(f"{row['item']}={row['value']:g}" for row in rows)
            self.say(f"  answers: {summary}")
            choice = self.choose(
                "  [Enter] record   r ask again",
                {"": "record", "record": "record", "r": "again", "again": "again"},
                "press Enter to record, r to ask again",
            )
            if choice is None:
                return None
            if choice == "record":
                return rows
