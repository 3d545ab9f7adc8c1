# Mistake: sari_task on cup, which no earlier phase has.
study: bad
version: "1"
participants:
  simulated: {count: 2}
phases:
  - name: demos
    tasks: [notepad]
    conditions: [noassist]
    trials_per_task: 3
  - name: revisit
    tasks: [notepad, cup]
    conditions: [sari_task]
    trials_per_task: 3
