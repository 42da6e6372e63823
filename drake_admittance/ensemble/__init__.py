"""Ensembles: K members of one scenario structure in one diagram
(:func:`diagram.build_ensemble`), K robots as model instances of one plant
(:mod:`plant`), the single-run systems on a leading member axis."""
