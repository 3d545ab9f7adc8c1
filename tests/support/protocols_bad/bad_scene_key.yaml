# Mistake: a scene key that SceneConfig does not have.
study: bad
version: "1"
scene:
  cupp: {x: 0.3, y: -0.5}
participants:
  simulated: {count: 2}
phases:
  - name: demos
    tasks: [notepad]
    conditions: [noassist]
    trials_per_task: 1
