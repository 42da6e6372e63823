"""Many runs: the Dask engine (``executor``), comparisons (``compare``) and
sweeps: the spec (``spec``, ``formula``), its expansion into runs
(``expand``), the results table (``table``), progress (``progress``), the
driver (``sweep``) and the study figures (``figures``)."""
