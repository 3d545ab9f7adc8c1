# Mistake: negative noise.
study: bad
version: "1"
participants:
  simulated: {count: 2, sigma: -0.1}
phases:
  - name: demos
    tasks: [notepad]
    conditions: [noassist]
    trials_per_task: 1
