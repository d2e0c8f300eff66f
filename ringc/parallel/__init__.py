"""Running independent jobs on every core (forked processes) or as Dask tasks, with the guard's
signal handling: a layer below both the Brian2 study (`ringc.experiments`) and the chip experiments
(`ringc.backends.dynapse1.experiments`), so neither imports the other for it."""
