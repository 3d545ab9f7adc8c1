# Mistake: an unclosed flow mapping.
study: bad
version: "1"
participants:
  simulated: {count: 2
phases:
  - name: demos
