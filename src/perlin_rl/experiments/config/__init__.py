"""What to run: the validated configs of a run and of a sweep, read from YAML and `--set`.

The start of a sweep's data flow: it imports no other part of the harness.
"""
