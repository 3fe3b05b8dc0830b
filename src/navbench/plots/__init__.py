"""Figures as pure functions from records to ``(fig, axes)``; matplotlib's object API only
(no pyplot state, no backend switching at import)."""
