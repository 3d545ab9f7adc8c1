# Mistake: no phases.
study: bad
version: "1"
participants:
  simulated: {count: 2}
