"""What to run: the validated configs of a run and of a sweep, read from YAML and `--set`.

The first room of a sweep's flow; it imports no other part of the harness.
"""
