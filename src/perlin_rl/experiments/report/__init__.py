"""What the runs say: the report of an output dir, its tables and plots, from the store alone.

The last room of a sweep's flow: it reads the store and imports nothing else of the harness.
"""
