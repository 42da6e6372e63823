"""Ensembles: K members of one study-mode scenario in one diagram, every
sampled Python system working on a leading member axis (see diagram.py)."""
