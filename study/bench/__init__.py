"""Benchmarks behind ``sari bench``, one file each; every one returns a JSON-ready dict.

- :mod:`~study.bench.safety`: the safety filter's latency against a fresh solve and ``np.clip``.
- :mod:`~study.bench.safety_fuzz`: adversarial calls per family; ``sari bench safety --fuzz``.
- :mod:`~study.bench.recorded_states`: filter inputs recorded in the scene; ``sari bench safety``.
- :mod:`~study.bench.sim`: control steps per second of physics and filter; ``sari bench sim``.
- :mod:`~study.bench.train`: one training round of the learned assistant; ``sari bench train``.
- :mod:`~study.bench.step`: the assisted control step; ``sari bench step``.
- :mod:`~study.bench.study`: CPU per participant, old vs new training; ``sari bench study``.
- :mod:`~study.bench.cpu`: the CPU ledger (training, simulation, physics, recording).
- :mod:`~study.bench.fit_quality`: held-out quality of two training settings; ``sari bench fit``.
- :mod:`~study.bench.machine`: what the numbers were measured on.

Import the module of the benchmark you run: each pulls in only what it needs.
"""
