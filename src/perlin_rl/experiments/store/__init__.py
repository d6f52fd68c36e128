"""What came of the runs: the results store of an output dir and its schema.

The sweep plans into it and writes each run's records; the reports read it alone.
"""
