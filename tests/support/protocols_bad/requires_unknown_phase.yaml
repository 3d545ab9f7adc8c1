# Mistake: requires a misspelt phase.
study: bad
version: "1"
participants:
  simulated: {count: 2}
phases:
  - name: learn
    tasks: [cup]
    conditions: [noassist]
    trials_per_task: 3
  - name: revisit
    requires: [lern]
    tasks: [cup]
    conditions: [sari_all]
    trials_per_task: 3
