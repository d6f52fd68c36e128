"""What trains the runs: the SB3 engine (one run per process) and the JAX engine (many at once).

Each turns run configs into the store's records; the sweep's backends call them.
"""
