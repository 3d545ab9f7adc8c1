# Mistake: the top level is a list.
- study: bad
- version: "1"
