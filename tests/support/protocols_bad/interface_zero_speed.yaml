# Mistake: max_speed must be > 0.
study: bad
version: "1"
interface: {max_speed: 0}
participants:
  simulated: {count: 2}
phases:
  - name: demos
    tasks: [notepad]
    conditions: [noassist]
    trials_per_task: 1
