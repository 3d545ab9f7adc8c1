# Mistake: no protocol at all (only this comment).
