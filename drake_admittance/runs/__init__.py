"""One run of a scenario: build, simulate, check and write its results
directory (``run``); the signals derived from a log (``derived``); the
stability conditions checked before a run (``stability``)."""
