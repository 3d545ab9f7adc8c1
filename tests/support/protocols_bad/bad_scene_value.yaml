# Mistake: a placement coordinate that is not a number.
study: bad
version: "1"
scene:
  cup: {x: 0.3, y: left}
participants:
  simulated: {count: 2}
phases:
  - name: demos
    tasks: [notepad]
    conditions: [noassist]
    trials_per_task: 1
