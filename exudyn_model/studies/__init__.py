"""Studies: many runs of the train, on a process pool or a Dask cluster, into one labelled store (docs/studies.md)."""
