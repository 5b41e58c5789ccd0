"""Studies: many runs of the train through a process pool or a Dask cluster into one labelled store (docs/studies.md)."""
