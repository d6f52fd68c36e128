"""Running a sweep: plan its runs into the store, hand them to a backend, drive them to the end.

`runner.run_sweep` is the one door; the backends (local, ray, jax) run the engines' runs.
"""
