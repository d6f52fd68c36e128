"""What the runs say: the report of an output dir, its tables and plots, from the store alone.

The end of a sweep's data flow: it reads the store and imports nothing else of the harness.
"""
