"""Figures of results directories (``plotting``, ``remake``) and the replay
page (``replay``: frames from a log; ``animate``: the Meshcat page)."""
