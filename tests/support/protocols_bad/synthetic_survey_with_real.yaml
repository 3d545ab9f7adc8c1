# Mistake: synthetic responder with real participants.
study: bad
version: "1"
participants:
  real: {input: joystick}
phases:
  - name: demos
    tasks: [notepad]
    conditions: [noassist]
    trials_per_task: 1
survey:
  scales: {prefer: 3}
  synthetic: true
