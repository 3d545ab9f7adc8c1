# Mistake: probe_max smaller than probe_after.
study: bad
version: "1"
participants:
  simulated: {count: 2, probe_after: 2.0, probe_max: 1.0}
phases:
  - name: demos
    tasks: [notepad]
    conditions: [noassist]
    trials_per_task: 1
