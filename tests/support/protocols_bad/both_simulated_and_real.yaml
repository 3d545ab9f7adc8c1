# Mistake: participants gives both simulated and real.
study: bad
version: "1"
participants:
  simulated: {count: 2}
  real: {input: joystick}
phases:
  - name: demos
    tasks: [notepad]
    conditions: [noassist]
    trials_per_task: 1
