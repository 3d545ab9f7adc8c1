# Mistake: a real name instead of a pseudonym.
study: bad
version: "1"
participants:
  real:
    input: keyboard
    ids: [P01, Alice]
phases:
  - name: demos
    tasks: [notepad]
    conditions: [noassist]
    trials_per_task: 1
