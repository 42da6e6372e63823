"""A run's results directory: the store that writes it without losing data
(``store``), its files and the ``Results`` loader (``directory``), a
comparison directory (``comparison``), the metrics (``metrics``) and moving a
directory between processes as bytes (``transport``)."""
