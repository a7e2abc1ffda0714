"""Randomized scenario families (a family YAML -> seeded SITL scenario mappings)
and the sweep runner that flies them.

family.py, generate.py and stats.py are pure: they import companion.core,
companion.animals, companion.configfiles and sim.scenario, and fly nothing or
read no clock. flight.py flies one (family, seed, config) through
companion.app.lockstep; store.py keeps results.jsonl; engine.py runs the
flights on Dask (distributed) with a tqdm bar."""
